// RunAssembler's count of contiguous steps, which `fgctl run` asks after every wake: states that
// come out of order, twice, or with a hole; which command the last step applied; the vendor its
// summary names.
#include "services/common/run_assembly.h"

#include "common/config/scenario.h"
#include "services/common/convert.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <initializer_list>
#include <string>

namespace fg::services {
namespace {

record::Sample state_sample(std::int64_t seq) {
  dds::PlantState state;
  state.vehicle_id = "uav0";
  state.seq = seq;
  state.sim_time_s = 0.05 * static_cast<double>(seq);
  return record::make_sample(state, dds::topics::kPlantState, seq, seq, "plant_sim");
}

void add_states(RunAssembler* run, std::initializer_list<std::int64_t> seqs) {
  for (const std::int64_t seq : seqs) run->add(state_sample(seq));
}

TEST(RunAssembler, NoStateMeansNoStep) {
  const RunAssembler run;
  EXPECT_EQ(run.contiguous_steps(), -1);
  EXPECT_EQ(run.last_state(), -1);
}

TEST(RunAssembler, CountsStatesInOrder) {
  RunAssembler run;
  add_states(&run, {0, 1, 2, 3});
  EXPECT_EQ(run.contiguous_steps(), 3);
  EXPECT_EQ(run.last_state(), 3);
}

TEST(RunAssembler, WaitsForTheFirstStateAndClosesAHoleWhenItsStateComes) {
  RunAssembler run;
  add_states(&run, {1, 2});
  EXPECT_EQ(run.contiguous_steps(), -1);
  add_states(&run, {0});
  EXPECT_EQ(run.contiguous_steps(), 2);
  add_states(&run, {4, 5, 6});
  EXPECT_EQ(run.contiguous_steps(), 2);
  EXPECT_EQ(run.last_state(), 6);
  add_states(&run, {3});
  EXPECT_EQ(run.contiguous_steps(), 6);
}

TEST(RunAssembler, AStateWrittenAgainCountsOnce) {
  RunAssembler run;
  add_states(&run, {0, 1, 1, 2, 0});
  EXPECT_EQ(run.contiguous_steps(), 2);
  EXPECT_EQ(run.samples(), 5U);
}

TEST(RunAssembler, OtherTopicsDoNotAdvanceTheSteps) {
  RunAssembler run;
  dds::ControlCommand command;
  command.vehicle_id = "uav0";
  command.seq = 0;
  run.add(record::make_sample(command, dds::topics::kControlCommand, 0, 0, "governor"));
  EXPECT_EQ(run.contiguous_steps(), -1);
  EXPECT_TRUE(run.has_command(0));
}

// The last step has no next state to say what the plant applied: its command is the one the
// governor's participant wrote (the writer of the step's status), not the first recorded.
TEST(RunAssembler, TheLastStepsCommandIsTheGovernorsNotTheFirstRecorded) {
  const config::LoadedScenario scenario =
      config::load_scenario_file(std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto");
  const std::string governor = "bbbbbbbbbbbbbbbbbbbbbbbb", stranger = "cccccccccccccccccccccccc";
  RunAssembler run;
  dds::PlantState state;
  state.vehicle_id = "uav0";
  state.x.assign(6, 0.0);
  state.u_applied = {19.62, 0.0};
  run.add(record::make_sample(state, dds::topics::kPlantState, 1, 1, "aaaaaaaaaaaaaaaaaaaaaaaa00000102"));
  dds::ControlCommand forged;
  forged.vehicle_id = "uav0";
  forged.u = {1e4, 50.0};
  run.add(record::make_sample(forged, dds::topics::kControlCommand, 2, 2, stranger + "00000103"));
  dds::ControlCommand command = forged;
  command.u = {19.0, 0.5};
  run.add(record::make_sample(command, dds::topics::kControlCommand, 3, 3, governor + "00000103"));
  dds::GovernorStatus status;
  status.vehicle_id = "uav0";
  run.add(record::make_sample(status, dds::topics::kGovernorStatus, 4, 4, governor + "00000203"));
  const auto result = run.result(scenario);
  ASSERT_EQ(result.steps.size(), 1u);
  EXPECT_DOUBLE_EQ(result.steps[0].u(0), 19.0);
  EXPECT_DOUBLE_EQ(result.steps[0].u(1), 0.5);
}

// The summary's vendor: the one the record names, or null where the record does not know the
// services' vendors (a record of `fgctl record`).
TEST(RunAssembler, TheSummaryNamesTheVendorOnlyWhenTheRecordDoes) {
  const auto scenario =
      config::load_scenario_file(std::string(FG_SOURCE_DIR) + "/deploy/scenarios/paper_fig3.textproto");
  RunAssembler run;
  for (std::int64_t k = 0; k <= 2; ++k) {
    dds::PlantState state;
    state.vehicle_id = "uav0";
    state.seq = k;
    state.sim_time_s = scenario.governor.sample_time * static_cast<double>(k);
    state.x = to_vector(scenario.initial_state);
    state.u_applied = {0.0, 0.0};
    run.add(record::make_sample(state, dds::topics::kPlantState, k, k, "plant_sim"));
  }
  EXPECT_TRUE(run.summary(scenario, "fg-nmpc", 5, "lockstep", "").vendor().has_null_value());
  EXPECT_EQ(run.summary(scenario, "fg-nmpc", 5, "lockstep", "cyclonedds").vendor().string_value(), "cyclonedds");
}

}  // namespace
}  // namespace fg::services
