// fg_perception: the ground-truth world of the scenario. Publishes the known obstacle map
// (fg/perception/obstacles, latched, versioned): every obstacle, or with a sensing radius only those
// the vehicle has come within range of (the "a priori unknown environment"). For every plant state
// it publishes the true clearance on the ground truth (fg/safety/clearance). Map versions start from
// the monotonic clock, so that a restarted perception's maps are newer than its predecessor's.
// --late-map S (fault injection, off by default) publishes every map version S seconds late.
#include "common/geometry/sensed_world.h"
#include "services/common/control_stack.h"
#include "services/common/convert.h"
#include "services/common/runtime.h"

#include <chrono>
#include <deque>
#include <vector>

namespace fg::services {
namespace {

using namespace std::chrono_literals;

int perception_main(int argc, char** argv) {
  auto options = standard_options();
  options.push_back({"sensing-radius", "M", "obstacles enter the map within this distance (0: all, the paper)", ""});
  options.push_back({"late-map", "S", "fault injection: publish each map version S seconds late", "0"});
  cli::Args args("fg_perception",
                 "Perception: publishes the known obstacle map (latched, versioned) and the true clearance\n"
                 "of every plant state on the ground-truth world (FCL distances).",
                 options);
  if (!args.parse(argc, argv, 1)) return cli::kOk;
  ServiceContext c = make_context(args, "perception");
  const auto& s = c.scenario;
  const double sensing_radius = args.has("sensing-radius") ? args.get_double("sensing-radius") : s.sensing_radius;
  if (!(sensing_radius >= 0.0)) throw cli::UsageError("--sensing-radius: must be >= 0");
  const double late_s = args.get_double("late-map");
  if (!(late_s >= 0.0) || late_s > 3600.0) throw cli::UsageError("--late-map: must be in [0, 3600] s");
  if (late_s > 0.0) FG_LOG_WARN("fault injection on: every map version %.2f s late", late_s);
  const auto lateness = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(late_s));
  const geometry::ObstacleMap truth = s.make_map();
  const model::PlanarQuadrotor plant(s.vehicle);

  auto& p = *c.participant;
  auto maps = p.writer<dds::ObstacleMap>(dds::topics::kObstacles, dds::QosProfile::kLatched);
  auto safety = p.writer<dds::SafetyStatus>(dds::topics::kSafety, dds::QosProfile::kReliableLog, writer_options());
  auto states = p.reader<dds::PlantState>(dds::topics::kPlantState, dds::QosProfile::kState, {}, {c.vehicle_id});

  geometry::SensedWorld sensed(truth, sensing_radius);
  std::uint64_t version = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch()).count());
  struct Pending {
    std::chrono::steady_clock::time_point due;
    dds::ObstacleMap map;
  };
  std::deque<Pending> pending;  // map versions not yet published (--late-map)
  auto publish_due = [&] {
    while (!pending.empty() && pending.front().due <= std::chrono::steady_clock::now()) {
      maps->write(pending.front().map);
      pending.pop_front();
    }
  };
  auto publish_map = [&] {
    const geometry::ObstacleMap map = sensed.known_map();
    dds::ObstacleMap message = to_message(map, sensed.known_ids(), c.vehicle_id, ++version);
    message.sensing_radius = sensing_radius;
    message.sensed_at = to_vec3(sensed.sensed_at());
    pending.push_back({std::chrono::steady_clock::now() + lateness, std::move(message)});
    publish_due();
    FG_LOG_INFO("map v%llu: %d of %d obstacles", static_cast<unsigned long long>(version), map.size(), truth.size());
  };
  sensed.sense(plant.position(s.initial_state));
  publish_map();
  const auto lower = plant.input_lower(), upper = plant.input_upper();
  while (!stop_requested()) {
    publish_due();
    dds::PlantState state;
    if (!states->take_within(state, pending.empty() ? 100ms : 10ms)) continue;
    Model::State x;
    Model::Input u;
    try {
      x = state_from(state.x, "plant state x");
      u = input_from(state.u_applied, "plant state u_applied");
    } catch (const ConversionError& e) {
      FG_LOG_WARN("state %lld rejected: %s", static_cast<long long>(state.seq), e.what());
      continue;
    }
    if (sensing_radius > 0.0 && sensed.sense(plant.position(x))) publish_map();
    dds::SafetyStatus status;
    status.vehicle_id = c.vehicle_id;
    status.seq = state.seq;
    status.sim_time_s = state.sim_time_s;
    if (truth.size() > 0) {
      const geometry::DistanceQuery nearest = truth.nearest(plant.position(x));
      status.min_clearance_m = nearest.distance;
      status.nearest_obstacle = nearest.obstacle;
      status.clearance_violated = nearest.distance < 0.0;
    } else {
      status.min_clearance_m = 1e9;
    }
    for (const auto& b : plant.state_bounds())
      if (x(b.index) < b.lower || x(b.index) > b.upper) status.state_bound_violated = true;
    status.input_bound_violated = (u.array() < lower.array()).any() || (u.array() > upper.array()).any();
    safety->write(status);
  }
  FG_LOG_INFO("stopped; map v%llu; %llu states rejected at the boundary", static_cast<unsigned long long>(version),
              static_cast<unsigned long long>(states->status().rejected));
  log_other_runs({{dds::topics::kPlantState, states->status()}});
  return cli::kOk;
}

}  // namespace
}  // namespace fg::services

int main(int argc, char** argv) {
  return fg::services::run_service("fg_perception", argc, argv, fg::services::perception_main);
}
