#include "services/governor/dds_nmpc_client.h"

#include <algorithm>
#include <cmath>

namespace fg::services {
namespace {

// ξ(0) must be x(k) (7b) and ξ(i+1) = f(ξ(i), μ(i)) (7c) to round-off of the solver's tolerance.
constexpr double kInitialStateTolerance = 1e-9;
constexpr double kDynamicsTolerance = 1e-6;

Reply not_solved(control::nmpc::SqpStatus status, std::string reason) {
  Reply r;
  r.solved = false;
  r.status = status;
  r.reason = std::move(reason);
  return r;
}

}  // namespace

DdsNmpcClient::DdsNmpcClient(const Model& model, dds::Writer<dds::NmpcRequest>& requests,
                             dds::Reader<dds::NmpcSolution>& solutions, std::string vehicle_id,
                             std::function<std::uint64_t()> map_version)
    : model_(&model), requests_(&requests), solutions_(&solutions), vehicle_id_(std::move(vehicle_id)),
      map_version_(std::move(map_version)) {}

std::string DdsNmpcClient::check(const Request& request, const Trajectory& solution) const {
  const double scale = std::max(1.0, request.x.lpNorm<Eigen::Infinity>());
  if ((solution.states.front() - request.x).lpNorm<Eigen::Infinity>() > kInitialStateTolerance * scale)
    return "xi(0) differs from x(k)";
  for (std::size_t i = 0; i < solution.inputs.size(); ++i) {
    const Model::State next = model_->step(solution.states[i], solution.inputs[i]);
    const double s = std::max(1.0, next.lpNorm<Eigen::Infinity>());
    if ((next - solution.states[i + 1]).lpNorm<Eigen::Infinity>() > kDynamicsTolerance * s)
      return "the trajectory does not satisfy the model at node " + std::to_string(i);
  }
  return {};
}

Reply DdsNmpcClient::solve(const Request& request) {
  ++counters_.requests;
  last_wait_seconds_ = last_solver_seconds_ = 0.0;
  const auto sent = Clock::now();
  const double budget_s =
      request.deadline == Clock::time_point::max() ? 1e9 : std::chrono::duration<double>(request.deadline - sent).count();
  if (budget_s <= 0.0) return not_solved(control::nmpc::SqpStatus::kDeadline, "no time left for the NMPC");
  const dds::ReaderStatus before = solutions_->status();
  if (before.matched_writers > 0 && before.alive_writers == 0) {
    ++counters_.solver_not_alive;
    return not_solved(control::nmpc::SqpStatus::kDeadline, "the NMPC service is not alive (liveliness lost)");
  }
  requests_->write(to_message(request, vehicle_id_, map_version_(), budget_s));
  const int horizon = request.warm_start.horizon();
  dds::NmpcSolution answer;
  for (;;) {
    const auto now = Clock::now();
    if (now >= request.deadline) {
      ++counters_.timeouts;
      last_wait_seconds_ = std::chrono::duration<double>(now - sent).count();
      return not_solved(control::nmpc::SqpStatus::kDeadline,
                        "no NMPC solution within " + std::to_string(static_cast<long>(budget_s * 1e3)) + " ms");
    }
    const auto left = request.deadline - now;
    if (!solutions_->take_within(answer, std::min<Clock::duration>(left, std::chrono::milliseconds(100)))) {
      const dds::ReaderStatus status = solutions_->status();
      if (status.matched_writers > 0 && status.alive_writers == 0) {
        ++counters_.solver_not_alive;
        return not_solved(control::nmpc::SqpStatus::kDeadline, "the NMPC service went away (liveliness lost)");
      }
      continue;
    }
    if (answer.seq != request.seq) {  // an answer to an older (timed-out) request
      ++counters_.stale;
      continue;
    }
    break;
  }
  last_wait_seconds_ = std::chrono::duration<double>(Clock::now() - sent).count();
  last_solver_seconds_ = answer.solve_time_s;
  Reply reply;
  try {
    reply = reply_from(answer, horizon);
  } catch (const ConversionError& e) {
    ++counters_.rejected;
    return not_solved(control::nmpc::SqpStatus::kNonFiniteInput, std::string("solution rejected: ") + e.what());
  }
  if (reply.solved) {
    if (const std::string why = check(request, reply.solution); !why.empty()) {
      ++counters_.rejected;
      return not_solved(control::nmpc::SqpStatus::kNonFiniteInput, "solution rejected: " + why);
    }
    ++counters_.solved;
  }
  return reply;
}

}  // namespace fg::services
