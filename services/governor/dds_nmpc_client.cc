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
                             SolutionTolerances tolerances, std::chrono::nanoseconds new_solver_grace)
    : model_(&model),
      requests_(&requests),
      solutions_(&solutions),
      vehicle_id_(std::move(vehicle_id)),
      map_(&map),
      map_version_(std::move(map_version)),
      tolerances_(tolerances),
      new_solver_grace_(new_solver_grace) {}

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

std::string DdsNmpcClient::reported_dead(const dds::ReaderStatus& solvers) {
  const auto now = Clock::now();
  if (solvers.matched_writers > matched_seen_) more_matched_ = now;  // a solver started, or restarted
  matched_seen_ = solvers.matched_writers;
  // None alive by its vendor's word ("liveliness lost"), or none matched at all ("none matched": a
  // killed service's writer is unmatched once its participant's lease ends), and no answer lately
  // to prove one alive. A solver that has just matched is not alive by Fast DDS's word until it
  // asserts itself (probed for 2 ms each, the first steps of a lockstep run would fall back while
  // the solver waits for its map): it is waited for the grace, then probed.
  if (solvers.alive_writers > 0 || (last_heard_ && now - *last_heard_ < kProofOfLife)) return {};
  if (solvers.matched_writers == 0) return "none matched";
  if (more_matched_ && now - *more_matched_ < new_solver_grace_) return {};
  return "liveliness lost";
}

Reply DdsNmpcClient::end(Reply reply) {
  in_flight_.reset();
  return reply;
}

Reply DdsNmpcClient::answered(Reply reply) {
  last_answered_seq_ = in_flight_->request.seq;
  last_wait_seconds_ = std::chrono::duration<double>(Clock::now() - in_flight_->sent).count();
  last_solver_seconds_ = reply.solve_seconds;
  return end(std::move(reply));
}

Reply DdsNmpcClient::without_solution() {
  if (in_flight_->unsolved) return answered(*in_flight_->unsolved);
  if (!in_flight_->rejection.empty())
    return answered(
        not_solved(control::nmpc::SqpStatus::kNonFiniteInput, "solution rejected: " + in_flight_->rejection));
  return end(not_solved(control::nmpc::SqpStatus::kDeadline, ""));
}

std::optional<Reply> DdsNmpcClient::start(const Request& request, const dds::ReaderStatus& solvers) {
  ++counters_.requests;
  in_flight_.reset();
  last_wait_seconds_ = last_solver_seconds_ = 0.0;
  const auto sent = Clock::now();
  const double budget_s = request.deadline == Clock::time_point::max()
                              ? 1e9
                              : std::chrono::duration<double>(request.deadline - sent).count();
  if (budget_s <= 0.0) return not_solved(control::nmpc::SqpStatus::kDeadline, "no time left for the NMPC");
  InFlight f;
  f.request = request;
  f.map_version = map_version_();
  f.budget_s = budget_s;
  f.message = to_message(request, vehicle_id_, f.map_version, budget_s);
  f.sent = f.last_sent = sent;
  f.probing = !reported_dead(solvers).empty();
  f.deadline = f.probing ? std::min(request.deadline, sent + kProbeWindow) : request.deadline;
  requests_->write(f.message);
  in_flight_ = std::move(f);
  return std::nullopt;
}

DdsNmpcClient::Clock::time_point DdsNmpcClient::next_check() const {
  const auto periodic = Clock::now() + std::chrono::milliseconds(100);
  return in_flight_ ? std::min(in_flight_->deadline, periodic) : periodic;
}

Reply DdsNmpcClient::at_deadline() {
  if (in_flight_->answers > 0) return without_solution();
  ++counters_.timeouts;
  last_wait_seconds_ = std::chrono::duration<double>(Clock::now() - in_flight_->sent).count();
  return end(
      not_solved(control::nmpc::SqpStatus::kDeadline,
                 "no NMPC solution within " + std::to_string(static_cast<long>(in_flight_->budget_s * 1e3)) + " ms"));
}

std::optional<Reply> DdsNmpcClient::on_time(const dds::ReaderStatus& solvers) {
  if (!in_flight_) return std::nullopt;
  InFlight& f = *in_flight_;
  if (const std::string gone = f.probing ? std::string() : reported_dead(solvers); !gone.empty()) {
    if (f.answers > 0) return without_solution();
    ++counters_.solver_not_alive;
    return end(not_solved(control::nmpc::SqpStatus::kDeadline, "the NMPC service went away (" + gone + ")"));
  }
  const auto now = Clock::now();
  if (now >= f.deadline) {
    if (f.probing && f.answers == 0) {
      if (const std::string gone = reported_dead(solvers); !gone.empty()) {
        ++counters_.solver_not_alive;
        return end(not_solved(control::nmpc::SqpStatus::kDeadline, "the NMPC service is not alive (" + gone + ")"));
      }
      f.probing = false;  // a solver matched or came alive during the probe: waited for as usual
      f.deadline = f.request.deadline;
      return std::nullopt;
    }
    return at_deadline();
  }
  // Volatile request/reply: a request written while a solver was still matching is lost to it, so
  // an unanswered one is written again (answers are matched by seq).
  if (f.answers == 0 && now - f.last_sent >= kResendAfter) {
    requests_->write(f.message);
    f.last_sent = Clock::now();
    ++counters_.resent;
  }
  return std::nullopt;
}

std::optional<Reply> DdsNmpcClient::on_answer(const dds::NmpcSolution& answer, const dds::ReaderStatus& solvers) {
  last_heard_ = Clock::now();
  if (in_flight_ && *last_heard_ >= in_flight_->request.deadline) {  // taken after the deadline: too late for it
    ++counters_.stale;
    return at_deadline();
  }
  const bool duplicate =
      last_answered_seq_ && answer.seq == *last_answered_seq_;  // another replica, later than the first
  if (!in_flight_ || duplicate || answer.seq < in_flight_->request.seq) {
    ++(duplicate ? counters_.duplicates : counters_.stale);  // stale: an answer to an older (timed-out) request
    if (in_flight_ && in_flight_->probing) {                 // proof of life: wait as for a live solver
      in_flight_->probing = false;
      in_flight_->deadline = in_flight_->request.deadline;
    }
    return std::nullopt;
  }
  InFlight& f = *in_flight_;
  if (f.probing) {
    f.probing = false;
    f.deadline = f.request.deadline;
  }
  ++f.answers;
  std::string reason;
  if (answer.seq > f.request.seq) {
    reason = "it answers request " + std::to_string(answer.seq) + ", not yet made";
  } else if (auto reply = accept(f.request, f.map_version, answer, &reason)) {
    if (reply->solved) {
      ++counters_.solved;
      return answered(std::move(*reply));
    }
    f.unsolved = std::move(reply);
  }
  if (!reason.empty()) {
    ++counters_.rejected;
    f.rejection = reason;
  }
  // Every live replica answered and none validly solved: no point waiting for the deadline.
  if (f.answers >= std::max(1, solvers.alive_writers)) return without_solution();
  return std::nullopt;
}

Reply DdsNmpcClient::solve(const Request& request) {
  if (auto reply = start(request, solutions_->status())) return *reply;
  dds::NmpcSolution answer;
  for (;;) {
    const auto wait = std::max<Clock::duration>(next_check() - Clock::now(), Clock::duration::zero());
    if (solutions_->take_within(answer, wait)) {
      if (auto reply = on_answer(answer, solutions_->status())) return *reply;
    } else if (auto reply = on_time(solutions_->status())) {
      return *reply;
    }
  }
}

}  // namespace fg::services
