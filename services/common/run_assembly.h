#pragma once
// A distributed run rebuilt from its recorded samples: the same SimulationResult the in-process
// simulator returns, so that `fgctl run` (live) and `fgctl report` (from a record file) summarise it
// with the one summarize() of common/record. The applied input of step k is the one the plant
// reports with state k + 1; the finely sampled trajectory is re-integrated from each recorded x(k)
// with the nominal plant (exact when the plant ran without noise or mismatch).
#include "common/config/scenario.h"
#include "common/control/simulation.h"
#include "common/record/run_outputs.h"
#include "common/record/topic_record.h"
#include "services/common/control_stack.h"

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace fg::services {

class RunAssembler {
 public:
  // The plant's own sequence: seq 0..steps, sim time seq × sample_time. Once told, a recorded state
  // outside it (written by anyone but the plant: a forged one) is not the plant's: it is counted
  // and left out, so that it can take no step's place.
  void expect(double sample_time, std::int64_t steps);
  // Takes what a summary needs (states, commands, governor status, NMPC solutions); ignores the rest.
  void add(const record::Sample& sample);
  std::uint64_t foreign_states() const { return foreign_states_; }

  // The last k such that states 0..k are all present (−1 if none).
  std::int64_t contiguous_steps() const { return contiguous_; }
  // The last state recorded (−1 if none); beyond contiguous_steps() when the record has a hole.
  std::int64_t last_state() const { return states_.empty() ? -1 : states_.rbegin()->first; }
  bool has_command(std::int64_t k) const { return commands_.count(k) > 0; }
  bool has_status(std::int64_t k) const { return statuses_.count(k) > 0; }
  std::uint64_t samples() const { return samples_; }

  control::SimulationResult<Model> result(const config::LoadedScenario& scenario) const;

  // summarize() of common/record, plus what only a distributed run has: the vendor(s) ("": not
  // recorded, null in the summary), the solver's own time, transport, command latency.
  record::RunSummary summary(const config::LoadedScenario& scenario, const std::string& controller, int horizon,
                             const std::string& mode, const std::string& vendor) const;

 private:
  // The command the last step (no next state) applied: the governor's (see step_commands_).
  const dds::ControlCommand* last_step_command(std::int64_t k) const;

  struct Stamped {
    std::int64_t source_ns = 0;
    std::int64_t receive_ns = 0;
  };
  double sample_time_ = 0.0;  // 0: not told (every state taken)
  std::int64_t steps_ = 0;
  std::uint64_t foreign_states_ = 0;
  std::map<std::int64_t, dds::PlantState> states_;
  std::map<std::int64_t, Stamped> state_times_;           // the first of a repeated state
  std::set<std::int64_t> repeated_states_;                // written again: the plant asked again for their command
  std::map<std::int64_t, dds::ControlCommand> commands_;  // the first of each step
  // Every command of each step with its writer's participant (GUID prefix), and the participant
  // that wrote each step's governor status: the last step's command is the governor's, not the
  // first recorded, which may be a stranger's (no next state says what the plant applied).
  std::map<std::int64_t, std::vector<std::pair<dds::ControlCommand, std::string>>> step_commands_;
  std::map<std::int64_t, std::string> status_writers_;
  std::vector<std::vector<double>> command_inputs_;  // u of every command recorded, repeats included
  std::map<std::int64_t, Stamped> command_times_;
  std::map<std::int64_t, dds::GovernorStatus> statuses_;
  std::uint64_t samples_ = 0;
  std::int64_t contiguous_ = -1;  // contiguous_steps(), advanced as states come (fgctl run asks after every wake)
};

}  // namespace fg::services
