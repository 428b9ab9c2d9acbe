#include "services/common/mission.h"

namespace fg::services {

std::vector<dds::TargetReference> mission_targets(const config::LoadedScenario& scenario,
                                                  const std::string& vehicle_id) {
  std::vector<dds::TargetReference> targets;
  targets.reserve(scenario.targets.size());
  for (std::size_t i = 0; i < scenario.targets.size(); ++i) {
    dds::TargetReference t;
    t.vehicle_id = vehicle_id;
    t.seq = static_cast<std::int64_t>(i);
    t.r = {scenario.targets[i].r(0), scenario.targets[i].r(1), 0.0};
    t.requested_at_s = scenario.targets[i].time;
    targets.push_back(t);
  }
  return targets;
}

void MissionPublisher::publish_until(double t) {
  while (next_ < targets_.size() && targets_[next_].requested_at_s <= t + 1e-9) writer_->write(targets_[next_++]);
}

}  // namespace fg::services
