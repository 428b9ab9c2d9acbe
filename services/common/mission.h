#pragma once
// The mission: a scenario's targets as fg/mission/target samples, written as their times come.
#include "common/config/scenario.h"
#include "common/dds/participant.h"

#include <cstddef>
#include <string>
#include <vector>

namespace fg::services {

// Target i of the scenario as sample seq i: r = [y, z, 0], applying from its time (requested_at_s).
// The governor flies toward the latest whose time has come.
std::vector<dds::TargetReference> mission_targets(const config::LoadedScenario& scenario,
                                                  const std::string& vehicle_id);

// Writes a mission's targets in order as their times come.
class MissionPublisher {
 public:
  MissionPublisher(std::vector<dds::TargetReference> targets, dds::Writer<dds::TargetReference>& writer)
      : targets_(std::move(targets)), writer_(&writer) {}
  // Every target not written yet whose time is at most t [s] (within 1e-9 s); +infinity: all.
  void publish_until(double t);
  std::size_t published() const { return next_; }

 private:
  std::vector<dds::TargetReference> targets_;
  dds::Writer<dds::TargetReference>* writer_;
  std::size_t next_ = 0;
};

}  // namespace fg::services
