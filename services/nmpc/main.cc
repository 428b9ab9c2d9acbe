// fg_nmpc: the stateless OCP solver behind fg/nmpc/request → fg/nmpc/solution. It solves with the
// obstacle map version the request names (it keeps the recent ones; a newer one is waited for) and
// says which version it used. Its --inject-* flags (off by default) make it a faulty solver.
#include "common/control/nmpc/nmpc_client.h"
#include "services/common/control_stack.h"
#include "services/common/convert.h"
#include "services/common/runtime.h"
#include "services/nmpc/answer_faults.h"

#include <chrono>
#include <map>
#include <memory>
#include <thread>

namespace fg::services {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// One OCP and solver per horizon asked for (the OCP's size is fixed by N), all reading one map
// object whose contents change with each new version.
class SolverPool {
 public:
  SolverPool(const config::LoadedScenario& scenario, const geometry::ObstacleMap& map) : scenario_(&scenario), map_(&map) {}
  control::nmpc::InProcessNmpcClient<Model>& client(int horizon) {
    auto& entry = entries_[horizon];
    if (!entry.stack) {
      entry.stack = std::make_unique<ControlStack>(*scenario_, horizon);
      entry.client = std::make_unique<control::nmpc::InProcessNmpcClient<Model>>(entry.stack->ocp, entry.stack->sqp, *map_);
      FG_LOG_INFO("OCP for N = %d built", horizon);
    }
    return *entry.client;
  }

 private:
  struct Entry {
    std::unique_ptr<ControlStack> stack;
    std::unique_ptr<control::nmpc::InProcessNmpcClient<Model>> client;
  };
  const config::LoadedScenario* scenario_;
  const geometry::ObstacleMap* map_;
  std::map<int, Entry> entries_;
};

// The obstacle maps received, by version: the last kKept of them.
class MapHistory {
 public:
  static constexpr std::size_t kKept = 16;
  void add(const dds::ObstacleMap& m) {
    by_version_[m.version] = m;
    while (by_version_.size() > kKept) by_version_.erase(by_version_.begin());
  }
  std::uint64_t newest() const { return by_version_.empty() ? 0 : by_version_.rbegin()->first; }
  const dds::ObstacleMap* find(std::uint64_t version) const {
    const auto it = by_version_.find(version);
    return it == by_version_.end() ? nullptr : &it->second;
  }

 private:
  std::map<std::uint64_t, dds::ObstacleMap> by_version_;
};

AnswerFaultSettings fault_settings(const cli::Args& args) {
  AnswerFaultSettings s;
  if (args.has("inject-latency-ms")) parse_latency(args.get("inject-latency-ms"), &s);
  if (args.has("inject-drop")) parse_drop(args.get("inject-drop"), &s);
  if (args.has("inject-corrupt")) parse_corruption(args.get("inject-corrupt"), &s);
  if (args.has("inject-window")) {
    parse_window(args.get("inject-window"), &s);
    if (!s.any()) throw cli::UsageError("--inject-window: bounds --inject-latency-ms, --inject-drop or --inject-corrupt; none is given");
  }
  const int seed = args.get_int("inject-seed");
  if (seed < 0) throw cli::UsageError("--inject-seed: must be >= 0");
  s.seed = static_cast<unsigned>(seed);
  return s;
}

int nmpc_main(int argc, char** argv) {
  auto options = standard_options();
  options.push_back({"inject-latency-ms", "A[-B]", "fault injection: answer A ms late (uniform in A..B)", ""});
  options.push_back({"inject-drop", "P", "fault injection: drop each answer with probability P", ""});
  options.push_back({"inject-corrupt", "P:KIND", "fault injection: corrupt a solved answer with probability P (nan | seq | collide)", ""});
  options.push_back({"inject-window", "A[-B]", "fault injection acts on the requests of simulated time [A, B) s only (seq x Ts)", ""});
  options.push_back({"inject-seed", "N", "seed of the injected faults", "1"});
  cli::Args args("fg_nmpc",
                 "The NMPC service: solves OCP (7)/(28) with the Gauss-Newton SQP for every\n"
                 "fg/nmpc/request and answers on fg/nmpc/solution with the solution, its status and\n"
                 "the obstacle map version it used.",
                 options);
  if (!args.parse(argc, argv, 1)) return cli::kOk;
  AnswerFaults faults(fault_settings(args));
  ServiceContext c = make_context(args, "nmpc");
  if (faults.enabled()) FG_LOG_WARN("fault injection on: %s", fault_settings(args).describe().c_str());
  auto& p = *c.participant;
  auto requests = p.reader<dds::NmpcRequest>(dds::topics::kNmpcRequest, dds::QosProfile::kRequestReply, {}, {c.vehicle_id});
  auto maps = p.reader<dds::ObstacleMap>(dds::topics::kObstacles, dds::QosProfile::kLatched, {}, {c.vehicle_id});
  auto solutions = p.writer<dds::NmpcSolution>(dds::topics::kNmpcSolution, dds::QosProfile::kRequestReply, writer_options());

  geometry::ObstacleMap map(c.scenario.vehicle.collision_radius);
  std::uint64_t map_version = 0;  // the version `map` holds
  MapHistory history;
  auto take_maps = [&] {
    dds::ObstacleMap m;
    while (maps->take(m)) {
      try {
        map_from(m);
        history.add(m);
        FG_LOG_INFO("obstacle map v%llu: %zu obstacles", static_cast<unsigned long long>(m.version), m.obstacles.size());
      } catch (const ConversionError& e) {
        FG_LOG_WARN("obstacle map rejected: %s", e.what());
      }
    }
  };
  // The map the request names if it is known, else the newest known.
  auto use_map = [&](std::uint64_t wanted) {
    const dds::ObstacleMap* m = history.find(wanted);
    if (!m) m = history.find(history.newest());
    if (m && m->version != map_version) {
      map = map_from(*m);
      map_version = m->version;
    }
  };
  // The model and PSC a "collide" corruption rolls out with.
  const auto faults_stack = faults.enabled() ? std::make_unique<ControlStack>(c.scenario, 1) : nullptr;
  SolverPool pool(c.scenario, map);
  std::uint64_t solved = 0, answered = 0, refused = 0;
  while (!stop_requested()) {
    take_maps();
    dds::NmpcRequest request;
    if (!requests->take_within(request, 100ms)) continue;
    const auto received = Clock::now();
    const auto deadline = received + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(request.deadline_s));
    // A request made with a newer map than ours: wait for it, within half the time granted.
    while (!history.find(request.map_version) && request.map_version > history.newest() &&
           Clock::now() < received + (deadline - received) / 2) {
      maps->wait(std::chrono::duration_cast<std::chrono::nanoseconds>((deadline - received) / 20));
      take_maps();
    }
    use_map(request.map_version);
    dds::NmpcSolution answer;
    try {
      Request r = request_from(request);
      r.deadline = deadline;
      const Reply reply = pool.client(r.warm_start.horizon()).solve(r);
      answer = to_message(reply, c.vehicle_id, request.seq, map_version, r.warm_start.horizon());
      if (reply.solved) ++solved;
    } catch (const ConversionError& e) {
      ++refused;
      answer.vehicle_id = c.vehicle_id;
      answer.seq = request.seq;
      answer.status = dds::SolverStatus::kRejected;
      answer.reason = std::string("request refused: ") + e.what();
      answer.map_version = map_version;
      FG_LOG_WARN("request %lld refused: %s", static_cast<long long>(request.seq), e.what());
    }
    if (faults.active_at(static_cast<double>(request.seq) * c.scenario.governor.sample_time)) {
      if (faults.drop()) {
        FG_LOG_INFO("injected: answer %lld dropped", static_cast<long long>(request.seq));
        continue;
      }
      if (const std::string how = faults.corrupt(&answer, faults_stack->model, faults_stack->law, map); !how.empty())
        FG_LOG_INFO("injected: answer %lld corrupted (%s)", static_cast<long long>(request.seq), how.c_str());
      std::this_thread::sleep_for(faults.latency());
    }
    try {
      solutions->write(answer);
    } catch (const dds::DdsError& e) {  // an injected NaN: the DDS boundary refuses it
      FG_LOG_INFO("answer %lld not sent: %s", static_cast<long long>(request.seq), e.what());
      continue;
    }
    ++answered;
  }
  FG_LOG_INFO("stopped: %llu requests answered, %llu solved, %llu refused, %llu samples rejected at the boundary",
              static_cast<unsigned long long>(answered), static_cast<unsigned long long>(solved),
              static_cast<unsigned long long>(refused), static_cast<unsigned long long>(requests->status().rejected));
  return cli::kOk;
}

}  // namespace
}  // namespace fg::services

int main(int argc, char** argv) { return fg::services::run_service("fg_nmpc", argc, argv, fg::services::nmpc_main); }
