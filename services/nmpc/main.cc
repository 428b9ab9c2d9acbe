// fg_nmpc: the stateless OCP solver behind fg/nmpc/request → fg/nmpc/solution. It solves with the
// latest obstacle map it has and says which version it used.
#include "common/control/nmpc/nmpc_client.h"
#include "services/common/control_stack.h"
#include "services/common/convert.h"
#include "services/common/runtime.h"

#include <chrono>
#include <map>
#include <memory>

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

int nmpc_main(int argc, char** argv) {
  cli::Args args("fg_nmpc",
                 "The NMPC service: solves OCP (7)/(28) with the Gauss-Newton SQP for every\n"
                 "fg/nmpc/request and answers on fg/nmpc/solution with the solution, its status and\n"
                 "the obstacle map version it used.",
                 standard_options());
  if (!args.parse(argc, argv, 1)) return cli::kOk;
  ServiceContext c = make_context(args, "nmpc");
  auto& p = *c.participant;
  auto requests = p.reader<dds::NmpcRequest>(dds::topics::kNmpcRequest, dds::QosProfile::kRequestReply, {}, {c.vehicle_id});
  auto maps = p.reader<dds::ObstacleMap>(dds::topics::kObstacles, dds::QosProfile::kLatched, {}, {c.vehicle_id});
  auto solutions = p.writer<dds::NmpcSolution>(dds::topics::kNmpcSolution, dds::QosProfile::kRequestReply, writer_options());

  geometry::ObstacleMap map(c.scenario.vehicle.collision_radius);
  std::uint64_t map_version = 0;
  auto take_maps = [&] {
    dds::ObstacleMap m;
    while (maps->take(m)) {
      if (m.version <= map_version) continue;
      try {
        map = map_from(m);
        map_version = m.version;
        FG_LOG_INFO("obstacle map v%llu: %d obstacles", static_cast<unsigned long long>(map_version), map.size());
      } catch (const ConversionError& e) {
        FG_LOG_WARN("obstacle map rejected: %s", e.what());
      }
    }
  };
  SolverPool pool(c.scenario, map);
  std::uint64_t solved = 0, answered = 0, refused = 0;
  while (!stop_requested()) {
    take_maps();
    dds::NmpcRequest request;
    if (!requests->take_within(request, 100ms)) continue;
    const auto received = Clock::now();
    const auto deadline = received + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(request.deadline_s));
    // A request made with a newer map than ours: wait for it, within half the time granted.
    while (request.map_version > map_version && Clock::now() < received + (deadline - received) / 2) {
      maps->wait(std::chrono::duration_cast<std::chrono::nanoseconds>((deadline - received) / 20));
      take_maps();
    }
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
    solutions->write(answer);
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
