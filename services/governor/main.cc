// fg_governor: Algorithm 1 as the loop master. On every plant state it runs one step of the
// governed NMPC (the NMPC across DDS, with a deadline) and publishes the command and its status.
#include "common/control/erg_psc.h"
#include "common/control/fg_nmpc.h"
#include "services/common/control_stack.h"
#include "services/common/convert.h"
#include "services/common/runtime.h"
#include "services/governor/dds_nmpc_client.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <optional>

namespace fg::services {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// Targets by the time they apply from; the one in force at t is the latest at or before t (the
// earliest before that, as the in-process simulator does).
class TargetSchedule {
 public:
  void add(const dds::TargetReference& target) { by_time_[target.requested_at_s] = from_vec3(target.r); }
  bool empty() const { return by_time_.empty(); }
  Eigen::Vector3d at(double t) const {
    auto it = by_time_.upper_bound(t + 1e-9);
    if (it == by_time_.begin()) return it->second;
    return std::prev(it)->second;
  }

 private:
  std::map<double, Eigen::Vector3d> by_time_;
};

int governor_main(int argc, char** argv) {
  auto options = standard_options();
  options.push_back({"controller", "NAME", "fg-nmpc | nmpc | erg-psc", "fg-nmpc"});
  options.push_back({"horizon", "N", "NMPC horizon N (default: the scenario's)", ""});
  options.push_back({"nmpc-deadline-ms", "MS", "time granted to the NMPC per step (default: 5000 lockstep)", "5000"});
  options.push_back({"degraded-mode", "on|off", "fg-nmpc: move v as ERG+PSC while the NMPC does not answer (beyond the paper)", "on"});
  options.push_back({"degraded-after", "N", "enter the degraded mode after N consecutive solver failures", "2"});
  cli::Args args("fg_governor",
                 "Algorithm 1 (the feasibility governor) as the loop master: on each fg/plant/state it\n"
                 "asks the NMPC service (fg/nmpc/request) by a deadline, checks the answer, and publishes\n"
                 "fg/control/command and fg/governor/status. When the NMPC is late, dead or wrong, the\n"
                 "POSS fallback of Algorithm 1 (lines 30-40) keeps the loop alive.",
                 options);
  if (!args.parse(argc, argv, 1)) return cli::kOk;
  const std::string controller_name = args.get("controller");
  if (controller_name != "fg-nmpc" && controller_name != "nmpc" && controller_name != "erg-psc")
    throw cli::UsageError("--controller: unknown '" + controller_name + "' (known: fg-nmpc, nmpc, erg-psc)");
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
  auto states = p.reader<dds::PlantState>(dds::topics::kPlantState, dds::QosProfile::kState, {}, {c.vehicle_id});
  auto maps = p.reader<dds::ObstacleMap>(dds::topics::kObstacles, dds::QosProfile::kLatched, {}, {c.vehicle_id});
  dds::QosOptions target_qos;
  target_qos.history_depth = 16;
  auto targets = p.reader<dds::TargetReference>(dds::topics::kTarget, dds::QosProfile::kLatched, target_qos, {c.vehicle_id});
  auto solutions = p.reader<dds::NmpcSolution>(dds::topics::kNmpcSolution, dds::QosProfile::kRequestReply, {}, {c.vehicle_id});
  auto requests = p.writer<dds::NmpcRequest>(dds::topics::kNmpcRequest, dds::QosProfile::kRequestReply, writer_options());
  auto commands = p.writer<dds::ControlCommand>(dds::topics::kControlCommand, dds::QosProfile::kCommand, writer_options());
  auto status_writer = p.writer<dds::GovernorStatus>(dds::topics::kGovernorStatus, dds::QosProfile::kStatus, writer_options());

  ControlStack stack(c.scenario, horizon);
  geometry::ObstacleMap known_map(c.scenario.vehicle.collision_radius);
  std::optional<std::uint64_t> map_version;
  TargetSchedule schedule;
  DdsNmpcClient client(stack.model, *requests, *solutions, c.vehicle_id, known_map, [&] { return map_version.value_or(0); });
  const auto budget = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(deadline_ms));
  std::unique_ptr<control::Controller<Model>> controller;
  if (controller_name == "fg-nmpc") {
    auto fg_nmpc = std::make_unique<control::FgNmpc<Model>>(stack.law, known_map, c.scenario.governor, client, horizon, budget);
    if (degraded_mode == "on") fg_nmpc->enable_degraded_mode(degraded_after);
    controller = std::move(fg_nmpc);
  } else if (controller_name == "nmpc")
    controller = std::make_unique<control::UngovernedNmpc<Model>>(stack.law, client, horizon);
  else
    controller = std::make_unique<control::ErgPsc<Model>>(stack.law, known_map, c.scenario.governor);

  auto drain_inputs = [&] {
    dds::ObstacleMap m;
    while (maps->take(m)) {
      if (map_version && m.version <= *map_version) continue;
      try {
        known_map = map_from(m);
        map_version = m.version;
        FG_LOG_INFO("obstacle map v%llu: %d obstacles", static_cast<unsigned long long>(m.version), known_map.size());
      } catch (const ConversionError& e) {
        FG_LOG_WARN("obstacle map rejected: %s", e.what());
      }
    }
    dds::TargetReference t;
    while (targets->take(t)) {
      schedule.add(t);
      FG_LOG_INFO("target %lld: [%.3f, %.3f] from t = %.2f s", static_cast<long long>(t.seq), t.r[0], t.r[1],
                  t.requested_at_s);
    }
  };

  FG_LOG_INFO("%s, N = %d, NMPC deadline %.1f ms, degraded mode %s; waiting for the obstacle map and a target",
              controller_name.c_str(), horizon, deadline_ms, degraded_mode.c_str());
  std::optional<std::int64_t> last_seq;
  dds::ControlCommand last_command;
  // Before the first step: the map and a target are needed; the NMPC service is waited for a while
  // (a request sent before it matched would be lost), then the loop starts without it, on the fallback.
  const auto started = Clock::now();
  auto warned = started;
  const bool uses_nmpc = controller_name != "erg-psc";
  bool nmpc_waited = !uses_nmpc;
  while (!stop_requested()) {
    drain_inputs();
    if (!nmpc_waited) {
      nmpc_waited = (requests->status().matched_readers > 0 && solutions->status().matched_writers > 0) ||
                    Clock::now() - started > 10s;
      if (nmpc_waited && Clock::now() - started > 10s && requests->status().matched_readers == 0)
        FG_LOG_WARN("no NMPC service after 10 s: starting on the fallback of Algorithm 1");
    }
    if (!map_version || schedule.empty() || !nmpc_waited) {
      if (Clock::now() - warned > 5s) {
        FG_LOG_WARN("still waiting for %s", !map_version ? "fg/perception/obstacles"
                                            : schedule.empty() ? "fg/mission/target" : "the NMPC service");
        warned = Clock::now();
      }
      maps->wait(20ms);
      continue;
    }
    dds::PlantState state;
    if (!states->take_within(state, 100ms)) continue;
    const auto received = Clock::now();
    if (last_seq && state.seq <= *last_seq) {
      if (state.seq == *last_seq) commands->write(last_command);  // the plant asked again
      continue;
    }
    Model::State x;
    try {
      x = state_from(state.x, "plant state x");
    } catch (const ConversionError& e) {
      FG_LOG_WARN("state %lld rejected: %s", static_cast<long long>(state.seq), e.what());
      continue;
    }
    drain_inputs();
    if (!last_seq) controller->reset(x);  // line 2 (also after a restart in the middle of a run)
    else if (state.seq != *last_seq + 1)
      FG_LOG_WARN("states %lld..%lld were not seen", static_cast<long long>(*last_seq + 1),
                  static_cast<long long>(state.seq - 1));
    control::StepRecord record;
    const Model::Input u = controller->step(static_cast<int>(state.seq), x, schedule.at(state.sim_time_s), record);
    last_command.vehicle_id = c.vehicle_id;
    last_command.seq = state.seq;
    last_command.u = to_vector(u);
    last_command.v = to_vec3(record.v);
    last_command.source = to_message(record.source);
    commands->write(last_command);
    last_seq = state.seq;
    dds::GovernorStatus status = to_message(record, c.vehicle_id);
    status.nmpc_time_s = client.last_solver_seconds();
    status.transport_time_s = std::max(0.0, client.last_wait_seconds() - client.last_solver_seconds());
    status.total_time_s = std::chrono::duration<double>(Clock::now() - received).count();
    status_writer->write(status);
    if (record.decision != control::Decision::kApplied && record.decision != control::Decision::kHeld)
      FG_LOG_DEBUG("step %lld: %s (%s)", static_cast<long long>(state.seq), control::decision_name(record.decision),
                   record.reason.c_str());
  }
  const auto& n = client.counters();
  FG_LOG_INFO("stopped after step %lld; NMPC requests %llu, solved %llu, timeouts %llu, stale %llu, duplicate %llu, "
              "resent %llu, rejected %llu, not alive %llu; states rejected %llu",
              static_cast<long long>(last_seq.value_or(-1)), static_cast<unsigned long long>(n.requests),
              static_cast<unsigned long long>(n.solved), static_cast<unsigned long long>(n.timeouts),
              static_cast<unsigned long long>(n.stale), static_cast<unsigned long long>(n.duplicates),
              static_cast<unsigned long long>(n.resent), static_cast<unsigned long long>(n.rejected),
              static_cast<unsigned long long>(n.solver_not_alive),
              static_cast<unsigned long long>(states->status().rejected));
  return cli::kOk;
}

}  // namespace
}  // namespace fg::services

int main(int argc, char** argv) { return fg::services::run_service("fg_governor", argc, argv, fg::services::governor_main); }
