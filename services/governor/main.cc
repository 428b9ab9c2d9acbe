// fg_governor: Algorithm 1 as the loop master (GovernorLoop, governor_loop.h), wired to DDS: the
// service's readers and writers, the NMPC client, and the controller the flags choose.
#include "services/common/control_stack.h"
#include "services/common/controllers.h"
#include "services/common/runtime.h"
#include "services/governor/dds_nmpc_client.h"
#include "services/governor/governor_loop.h"

#include <chrono>
#include <memory>
#include <string>

namespace fg::services {
namespace {

using Clock = std::chrono::steady_clock;

int governor_main(int argc, char** argv) {
  auto options = standard_options();
  options.push_back({"controller", "NAME", "fg-nmpc | nmpc | erg-psc", "fg-nmpc"});
  options.push_back({"horizon", "N", "NMPC horizon N (default: the scenario's)", ""});
  options.push_back({"nmpc-deadline-ms", "MS", "time granted to the NMPC per step (default: 5000 lockstep)", "5000"});
  options.push_back({"degraded-mode", "on|off",
                     "fg-nmpc: move v as ERG+PSC while the NMPC does not answer (beyond the paper)", "on"});
  options.push_back({"degraded-after", "N", "enter the degraded mode after N consecutive solver failures", "2"});
  cli::Args args("fg_governor",
                 "Algorithm 1 (the feasibility governor) as the loop master: on each fg/plant/state it\n"
                 "asks the NMPC service (fg/nmpc/request) by a deadline, checks the answer, and publishes\n"
                 "fg/control/command and fg/governor/status. When the NMPC is late, dead or wrong, the\n"
                 "POSS fallback of Algorithm 1 (lines 30-40) keeps the loop alive.",
                 options);
  if (!args.parse(argc, argv, 1)) return cli::kOk;
  const ControllerKind kind = controller_option(args.get("controller"), "--controller");
  const double deadline_ms = args.get_double("nmpc-deadline-ms");
  if (!(deadline_ms > 0.0)) throw cli::UsageError("--nmpc-deadline-ms: must be > 0");
  const std::string degraded_mode = args.get("degraded-mode");
  if (degraded_mode != "on" && degraded_mode != "off")
    throw cli::UsageError("--degraded-mode: '" + degraded_mode + "' (known: on, off)");
  const int degraded_after = args.get_int("degraded-after");
  if (degraded_after < 1) throw cli::UsageError("--degraded-after: must be >= 1");
  ServiceContext c = make_context(args, "governor");
  const int horizon = args.has("horizon") ? args.get_int("horizon") : c.scenario.nmpc.horizon;
  if (horizon < 1 || horizon > dds::bounds::kMaxHorizon)
    throw cli::UsageError("--horizon: must be in 1.." + std::to_string(dds::bounds::kMaxHorizon));

  auto& p = *c.participant;
  GovernorLoop loop(c.vehicle_id, c.scenario.vehicle.collision_radius, c.scenario.governor.sample_time,
                    writer_service(p, c.run_id));
  auto states = p.reader<dds::PlantState>(dds::topics::kPlantState, dds::QosProfile::kState, {},
                                          dds::ReaderOptions(c.vehicle_id, [&loop] { loop.on_states(); }));
  auto maps = p.reader<dds::ObstacleMap>(dds::topics::kObstacles, dds::QosProfile::kLatched, {}, {c.vehicle_id});
  auto targets = p.reader<dds::TargetReference>(dds::topics::kTarget, dds::QosProfile::kLatched, target_qos_options(),
                                                {c.vehicle_id});
  auto solutions = p.reader<dds::NmpcSolution>(dds::topics::kNmpcSolution, dds::QosProfile::kRequestReply, {},
                                               dds::ReaderOptions(c.vehicle_id, [&loop] { loop.on_solutions(); }));
  auto requests = p.writer<dds::NmpcRequest>(dds::topics::kNmpcRequest, dds::QosProfile::kRequestReply,
                                             trajectory_writer_options());
  auto commands =
      p.writer<dds::ControlCommand>(dds::topics::kControlCommand, dds::QosProfile::kCommand, writer_options());
  auto status_writer =
      p.writer<dds::GovernorStatus>(dds::topics::kGovernorStatus, dds::QosProfile::kStatus, writer_options());

  ControlStack stack(c.scenario, horizon);
  DdsNmpcClient client(stack.model, *requests, *solutions, c.vehicle_id, loop.map(),
                       [&loop] { return loop.map_version(); });
  const auto budget =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(deadline_ms));
  ControllerOptions controller_options;
  controller_options.nmpc_budget = budget;
  controller_options.degraded_after = degraded_mode == "on" ? degraded_after : 0;
  const std::unique_ptr<control::Controller<Model>> controller =
      make_controller(kind, stack, loop.map(), c.scenario.governor, client, horizon, controller_options);

  // The callbacks stop touching the controller and the client before these go (the readers, which
  // call them, were made before and go after).
  struct Detach {
    GovernorLoop& loop;
    ~Detach() { loop.detach(); }
  } detach{loop};
  loop.attach({controller.get(), &client, states.get(), solutions.get(), maps.get(), targets.get(), requests.get(),
               commands.get(), status_writer.get()});
  FG_LOG_INFO("%s, N = %d, NMPC deadline %.1f ms, degraded mode %s; waiting for the obstacle map and a target",
              controller_name(kind), horizon, deadline_ms, degraded_mode.c_str());
  loop.run(uses_nmpc(kind));
  loop.detach();
  const auto& n = client.counters();
  FG_LOG_INFO(
      "stopped after step %lld; NMPC requests %llu, solved %llu, timeouts %llu, stale %llu, duplicate %llu, "
      "resent %llu, rejected %llu, not alive %llu; states rejected %llu at the boundary, %llu refused out of "
      "sequence, %llu resumptions",
      static_cast<long long>(loop.last_seq()), static_cast<unsigned long long>(n.requests),
      static_cast<unsigned long long>(n.solved), static_cast<unsigned long long>(n.timeouts),
      static_cast<unsigned long long>(n.stale), static_cast<unsigned long long>(n.duplicates),
      static_cast<unsigned long long>(n.resent), static_cast<unsigned long long>(n.rejected),
      static_cast<unsigned long long>(n.solver_not_alive), static_cast<unsigned long long>(states->status().rejected),
      static_cast<unsigned long long>(loop.states_refused()), static_cast<unsigned long long>(loop.resumptions()));
  if (loop.held_dropped() > 0)
    FG_LOG_WARN("%llu maps or targets of writers not yet discovered dropped (more than %zu held at once)",
                static_cast<unsigned long long>(loop.held_dropped()), WriterFilter::kMaxHeld);
  if (loop.targets_refused() > 0)
    FG_LOG_WARN("%llu targets refused (not written by fgctl's mission)",
                static_cast<unsigned long long>(loop.targets_refused()));
  if (const std::string refused = loop.map_refusals(); !refused.empty())
    FG_LOG_WARN("obstacle maps refused (not the vehicle's perception's, or versions that do not go forward): %s",
                refused.c_str());
  log_other_runs({{dds::topics::kPlantState, states->status()},
                  {dds::topics::kObstacles, maps->status()},
                  {dds::topics::kTarget, targets->status()},
                  {dds::topics::kNmpcSolution, solutions->status()}});
  return cli::kOk;
}

}  // namespace
}  // namespace fg::services

int main(int argc, char** argv) {
  return fg::services::run_service("fg_governor", argc, argv, fg::services::governor_main);
}
