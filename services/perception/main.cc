// fg_perception: the ground-truth world of the scenario (perception_loop.h): the known obstacle map
// on fg/perception/obstacles (latched, versioned) and the true clearance of every plant state on
// fg/safety/clearance. --late-map S (fault injection, off by default) publishes every map version
// S seconds late.
#include "services/common/runtime.h"
#include "services/perception/perception_loop.h"

#include <chrono>

namespace fg::services {
namespace {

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
  const auto lateness =
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(late_s));
  auto& p = *c.participant;
  auto maps = p.writer<dds::ObstacleMap>(dds::topics::kObstacles, dds::QosProfile::kLatched);
  auto safety = p.writer<dds::SafetyStatus>(dds::topics::kSafety, dds::QosProfile::kReliableLog, writer_options());
  auto states = p.reader<dds::PlantState>(dds::topics::kPlantState, dds::QosProfile::kState, {}, {c.vehicle_id});
  const auto first_version = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
          .count());
  PerceptionLoop loop(s, c.vehicle_id, sensing_radius, lateness, first_version,
                      {states.get(), maps.get(), safety.get()});
  loop.start();
  while (!stop_requested()) loop.step(loop.wait());
  FG_LOG_INFO("stopped; map v%llu; %llu states rejected at the boundary",
              static_cast<unsigned long long>(loop.version()),
              static_cast<unsigned long long>(states->status().rejected));
  log_other_runs({{dds::topics::kPlantState, states->status()}});
  return cli::kOk;
}

}  // namespace
}  // namespace fg::services

int main(int argc, char** argv) {
  return fg::services::run_service("fg_perception", argc, argv, fg::services::perception_main);
}
