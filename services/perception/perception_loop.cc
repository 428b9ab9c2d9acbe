#include "services/perception/perception_loop.h"

#include "services/common/convert.h"
#include "services/common/runtime.h"

namespace fg::services {

using namespace std::chrono_literals;

PerceptionLoop::PerceptionLoop(const config::LoadedScenario& scenario, std::string vehicle_id, double sensing_radius,
                               Clock::duration lateness, std::uint64_t first_version, Endpoints endpoints)
    : vehicle_id_(std::move(vehicle_id)),
      sensing_radius_(sensing_radius),
      lateness_(lateness),
      plant_(scenario.vehicle),
      truth_(scenario.make_map()),
      initial_state_(scenario.initial_state),
      sensed_(truth_, sensing_radius),
      version_(first_version),
      endpoints_(endpoints) {}

void PerceptionLoop::start() {
  sensed_.sense(plant_.position(initial_state_));
  publish_map();
}

PerceptionLoop::Clock::duration PerceptionLoop::wait() const { return pending_.empty() ? 100ms : 10ms; }

void PerceptionLoop::publish_due() {
  while (!pending_.empty() && pending_.front().due <= Clock::now()) {
    endpoints_.maps->write(pending_.front().map);
    pending_.pop_front();
  }
}

void PerceptionLoop::publish_map() {
  const geometry::ObstacleMap map = sensed_.known_map();
  dds::ObstacleMap message = to_message(map, sensed_.known_ids(), vehicle_id_, ++version_);
  message.sensing_radius = sensing_radius_;
  message.sensed_at = to_vec3(sensed_.sensed_at());
  pending_.push_back({Clock::now() + lateness_, std::move(message)});
  publish_due();
  FG_LOG_INFO("map v%llu: %d of %d obstacles", static_cast<unsigned long long>(version_), map.size(), truth_.size());
}

bool PerceptionLoop::step(Clock::duration wait) {
  publish_due();
  dds::PlantState state;
  if (!endpoints_.states->take_within(state, wait)) return false;
  Model::State x;
  Model::Input u;
  try {
    x = state_from(state.x, "plant state x");
    u = input_from(state.u_applied, "plant state u_applied");
  } catch (const ConversionError& e) {
    FG_LOG_WARN("state %lld rejected: %s", static_cast<long long>(state.seq), e.what());
    return true;
  }
  if (sensing_radius_ > 0.0 && sensed_.sense(plant_.position(x))) publish_map();
  dds::SafetyStatus status;
  status.vehicle_id = vehicle_id_;
  status.seq = state.seq;
  status.sim_time_s = state.sim_time_s;
  if (truth_.size() > 0) {
    const geometry::DistanceQuery nearest = truth_.nearest(plant_.position(x));
    status.min_clearance_m = nearest.distance;
    status.nearest_obstacle = nearest.obstacle;
    status.clearance_violated = nearest.distance < 0.0;
  } else {
    status.min_clearance_m = 1e9;
  }
  for (const auto& b : plant_.state_bounds())
    if (x(b.index) < b.lower || x(b.index) > b.upper) status.state_bound_violated = true;
  status.input_bound_violated =
      (u.array() < plant_.input_lower().array()).any() || (u.array() > plant_.input_upper().array()).any();
  endpoints_.safety->write(status);
  return true;
}

}  // namespace fg::services
