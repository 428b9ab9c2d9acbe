#include "services/governor/dds_nmpc_client.h"

#include <algorithm>
#include <cmath>

namespace fg::services {
namespace {

// A request unanswered this long is written again.
constexpr std::chrono::milliseconds kResendAfter(250);
// An answer taken this recently proves the solver alive whatever its vendor says (the request/reply
// lease, common/dds/qos.cc); without one, a solver reported not alive is awaited this long only.
constexpr std::chrono::milliseconds kProofOfLife(500);
constexpr std::chrono::milliseconds kProbeWindow(2);

Reply not_solved(control::nmpc::SqpStatus status, std::string reason) {
  Reply r;
  r.solved = false;
  r.status = status;
  r.reason = std::move(reason);
  return r;
}

double relative_scale(double value) { return std::max(1.0, std::abs(value)); }

}  // namespace

DdsNmpcClient::DdsNmpcClient(const Model& model, dds::Writer<dds::NmpcRequest>& requests,
                             dds::Reader<dds::NmpcSolution>& solutions, std::string vehicle_id,
                             const geometry::ObstacleMap& map, std::function<std::uint64_t()> map_version,
                             SolutionTolerances tolerances)
    : model_(&model), requests_(&requests), solutions_(&solutions), vehicle_id_(std::move(vehicle_id)), map_(&map),
      map_version_(std::move(map_version)), tolerances_(tolerances) {}

std::string DdsNmpcClient::check(const Request& request, std::uint64_t map_version, const dds::NmpcSolution& answer,
                                 const Trajectory& solution) const {
  // The NMPC solves with the map version it was asked for (it keeps recent versions): any other
  // version is one whose constraints the governor did not ask for, or does not know.
  if (answer.map_version != map_version)
    return "solved on map v" + std::to_string(answer.map_version) + ", asked for v" + std::to_string(map_version);
  const double scale = std::max(1.0, request.x.lpNorm<Eigen::Infinity>());
  if ((solution.states.front() - request.x).lpNorm<Eigen::Infinity>() > tolerances_.initial_state * scale)
    return "xi(0) differs from x(k)";  // (7b)
  const auto& plant = model_->continuous();
  const Model::Input lower = plant.input_lower(), upper = plant.input_upper();
  for (std::size_t i = 0; i < solution.inputs.size(); ++i)
    for (int j = 0; j < Model::kInputs; ++j) {
      const double u = solution.inputs[i](j);
      if (u < lower(j) - tolerances_.input_bounds * relative_scale(lower(j)) ||
          u > upper(j) + tolerances_.input_bounds * relative_scale(upper(j)))
        return "mu outside the input bounds at node " + std::to_string(i);  // (7d), U
    }
  for (std::size_t i = 0; i < solution.states.size(); ++i) {
    const Model::State& xi = solution.states[i];
    for (const auto& b : plant.state_bounds())
      if (xi(b.index) < b.lower - tolerances_.state_bounds * relative_scale(b.lower) ||
          xi(b.index) > b.upper + tolerances_.state_bounds * relative_scale(b.upper))
        return "xi outside the " + b.name + " bound at node " + std::to_string(i);  // (7d), X
    if (map_->size() > 0 && map_->min_distance(plant.position(xi)) < -tolerances_.clearance_m)
      return "xi inside an obstacle of the governor's map at node " + std::to_string(i);  // (7e)
  }
  for (std::size_t i = 0; i < solution.inputs.size(); ++i) {
    const Model::State next = model_->step(solution.states[i], solution.inputs[i]);
    const double s = std::max(1.0, next.lpNorm<Eigen::Infinity>());
    if ((next - solution.states[i + 1]).lpNorm<Eigen::Infinity>() > tolerances_.dynamics * s)
      return "the trajectory does not satisfy the model at node " + std::to_string(i);  // (7c)
  }
  return {};
}

std::optional<Reply> DdsNmpcClient::accept(const Request& request, std::uint64_t map_version,
                                           const dds::NmpcSolution& answer, std::string* reason) {
  Reply reply;
  try {
    reply = reply_from(answer, request.warm_start.horizon());
  } catch (const ConversionError& e) {
    *reason = e.what();
    return std::nullopt;
  }
  if (!reply.solved) return reply;  // a valid answer: the solver did not solve
  *reason = check(request, map_version, answer, reply.solution);
  if (!reason->empty()) return std::nullopt;
  return reply;
}

Reply DdsNmpcClient::solve(const Request& request) {
  ++counters_.requests;
  last_wait_seconds_ = last_solver_seconds_ = 0.0;
  const auto sent = Clock::now();
  const double budget_s =
      request.deadline == Clock::time_point::max() ? 1e9 : std::chrono::duration<double>(request.deadline - sent).count();
  if (budget_s <= 0.0) return not_solved(control::nmpc::SqpStatus::kDeadline, "no time left for the NMPC");
  // Why no solver is waited for: none alive by its vendor's word ("liveliness lost"), or none
  // matched at all ("none matched": a killed service's writer is unmatched once its participant's
  // lease ends), and no answer lately to prove one alive; empty while one is.
  const auto reported_dead = [&]() -> std::string {
    const dds::ReaderStatus status = solutions_->status();
    if (status.alive_writers > 0 || (last_heard_ && Clock::now() - *last_heard_ < kProofOfLife)) return {};
    return status.matched_writers == 0 ? "none matched" : "liveliness lost";
  };
  bool probing = !reported_dead().empty();
  Clock::time_point deadline = probing ? std::min(request.deadline, sent + kProbeWindow) : request.deadline;
  const std::uint64_t map_version = map_version_();
  const dds::NmpcRequest message = to_message(request, vehicle_id_, map_version, budget_s);
  requests_->write(message);
  auto last_sent = sent;
  const auto answered = [&](const Reply& reply) {
    last_answered_seq_ = request.seq;
    last_wait_seconds_ = std::chrono::duration<double>(Clock::now() - sent).count();
    last_solver_seconds_ = reply.solve_seconds;
    return reply;
  };
  int answers = 0;                  // to this request, valid or not
  std::optional<Reply> unsolved;    // a valid answer saying the solver did not solve
  std::string rejection;            // why the last invalid answer was rejected
  auto without_solution = [&]() {
    if (unsolved) return answered(*unsolved);
    if (!rejection.empty()) return answered(not_solved(control::nmpc::SqpStatus::kNonFiniteInput, "solution rejected: " + rejection));
    return not_solved(control::nmpc::SqpStatus::kDeadline, "");
  };
  dds::NmpcSolution answer;
  for (;;) {
    const auto now = Clock::now();
    if (now >= deadline) {
      if (answers > 0) return without_solution();
      if (probing) {
        if (const std::string gone = reported_dead(); !gone.empty()) {
          ++counters_.solver_not_alive;
          return not_solved(control::nmpc::SqpStatus::kDeadline, "the NMPC service is not alive (" + gone + ")");
        }
        probing = false;  // a solver matched or came alive during the probe: waited for as usual
        deadline = request.deadline;
        continue;
      }
      ++counters_.timeouts;
      last_wait_seconds_ = std::chrono::duration<double>(now - sent).count();
      return not_solved(control::nmpc::SqpStatus::kDeadline,
                        "no NMPC solution within " + std::to_string(static_cast<long>(budget_s * 1e3)) + " ms");
    }
    const auto left = deadline - now;
    if (!solutions_->take_within(answer, std::min<Clock::duration>(left, std::chrono::milliseconds(100)))) {
      if (const std::string gone = probing ? std::string() : reported_dead(); !gone.empty()) {
        if (answers > 0) return without_solution();
        ++counters_.solver_not_alive;
        return not_solved(control::nmpc::SqpStatus::kDeadline, "the NMPC service went away (" + gone + ")");
      }
      // Volatile request/reply: a request written while a solver was still matching is lost to it,
      // so an unanswered one is written again (answers are matched by seq).
      if (answers == 0 && Clock::now() - last_sent >= kResendAfter) {
        requests_->write(message);
        last_sent = Clock::now();
        ++counters_.resent;
      }
      continue;
    }
    last_heard_ = Clock::now();
    if (probing) {  // proof of life, if only an older request's answer: wait as for a live solver
      probing = false;
      deadline = request.deadline;
    }
    if (last_answered_seq_ && answer.seq == *last_answered_seq_) {  // another replica, later than the first
      ++counters_.duplicates;
      continue;
    }
    if (answer.seq < request.seq) {  // an answer to an older (timed-out) request
      ++counters_.stale;
      continue;
    }
    ++answers;
    std::string reason;
    if (answer.seq > request.seq) {
      reason = "it answers request " + std::to_string(answer.seq) + ", not yet made";
    } else if (auto reply = accept(request, map_version, answer, &reason)) {
      if (reply->solved) {
        ++counters_.solved;
        return answered(*reply);
      }
      unsolved = std::move(reply);
    }
    if (!reason.empty()) {
      ++counters_.rejected;
      rejection = reason;
    }
    // Every live replica answered and none validly solved: no point waiting for the deadline.
    if (answers >= std::max(1, solutions_->status().alive_writers)) return without_solution();
  }
}

}  // namespace fg::services
