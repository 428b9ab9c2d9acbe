#pragma once
// Algorithm 1: the combined FG & NMPC laws, line for line, and the ungoverned NMPC baseline (v = r).
// The NMPC is reached only through an NmpcClient (a deadline, or a reason why not).
// Beyond the paper, an optional degraded mode (off unless enabled): after a number of consecutive
// solver failures, and once the PSC prediction from x(k) under v(k−1) is safe (Δ(x(k), v(k−1)) >= 0),
// v moves as in ERG+PSC (erg_psc.h) instead of being frozen, the command is the PSC (29), and the
// backup ξ becomes the PSC rollout; each step still asks the NMPC (warm-started from that rollout),
// whose first solution passing line 23 hands control back.
#include "common/control/controller.h"
#include "common/control/governor/dynamic_safety_margin.h"
#include "common/control/governor/reference_steering.h"
#include "common/control/governor/trajectory_bounds.h"
#include "common/control/nmpc/nmpc_client.h"
#include "common/control/terminal_law.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>

namespace fg::control {

// N steps of the saturated PSC from x under v: the warm start of line 4, where no NMPC
// trajectory exists yet.
template <class Model>
Trajectory<Model> psc_rollout(const TerminalLaw<Model>& law, const typename Model::State& x,
                              const typename Model::Reference& v, int horizon) {
  Trajectory<Model> t;
  t.states.push_back(x);
  for (int i = 0; i < horizon; ++i) {
    t.inputs.push_back(law(t.states.back(), v));
    t.states.push_back(law.model().step(t.states.back(), t.inputs.back()));
  }
  return t;
}

template <class Model>
class FgNmpc final : public Controller<Model> {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Reference = typename Model::Reference;
  using Clock = std::chrono::steady_clock;
  using Reply = nmpc::NmpcReply<Model>;

  // `budget`: the NMPC deadline measured from the request (infinite by default: lockstep).
  FgNmpc(const TerminalLaw<Model>& law, const geometry::ObstacleMap& map, const GovernorTuning& tuning,
         nmpc::NmpcClient<Model>& client, int horizon, Clock::duration budget = Clock::duration::max())
      : law_(&law),
        map_(&map),
        obstacle_margin_(tuning.obstacle_margin),
        schedule_(tuning),
        dsm_(law, map, tuning),
        steering_(law.model(), map, tuning),
        client_(&client),
        horizon_(horizon),
        budget_(budget) {}

  void set_known_region(const Eigen::Vector3d& centre, double radius) override {
    dsm_.set_known_region(centre, radius);
  }

  // Degraded mode after `failures` consecutive solver failures (0: never, the paper's Algorithm 1).
  void enable_degraded_mode(int failures) { degraded_after_ = failures; }

  void reset(const State& x0) override {
    first_ = true;
    failures_ = 0;
    psc_backup_ = false;
    pending_.reset();
    const auto& plant = law_->model().continuous();
    v_ = plant.reference_position(plant.reference_of_state(x0));  // line 2
    kappa_ = schedule_.initial;
    steering_.reset();
  }

  Input step(int k, const State& x, const Eigen::Vector3d& r, StepRecord& record) override {
    StepStart<Model> started = begin(k, x, r, record);
    if (!started.request) return started.input;
    return finish(client_->solve(*started.request), record);  // lines 4 / 20 through the client
  }

  // Up to the NMPC request of line 4 (k = 0), line 20, or the degraded mode's; or the whole step
  // when it asks none (lines 36-40).
  StepStart<Model> begin(int k, const State& x, const Eigen::Vector3d& r, StepRecord& record) override {
    if (pending_) throw std::logic_error("FgNmpc::begin: the step before was not finished");
    Pending p;
    p.started = Clock::now();
    p.x = x;
    record.k = k;
    record.r = r;
    StepStart<Model> out;
    if (first_) {  // lines 1-8
      first_ = false;
      p.branch = Branch::kInitial;
      p.v = v_;
      const Reference v = to_reference(v_);                                // line 3: v(0) = v(−1)
      out.request = request(k, x, v, psc_rollout(*law_, x, v, horizon_));  // line 4
    } else if (degraded(x, record)) {
      p.branch = Branch::kDegraded;
      p.guess = steering_.guess(v_, r, record.dsm.value, kappa_);  // lines 11-18, Δ⁺ = Δ(x(k), v(k−1))
      record.static_iterations = p.guess.iterations;
      p.v = p.guess.admissible ? p.guess.v : v_;
      const Reference v = to_reference(p.v);
      out.request = request(k, x, v, psc_rollout(*law_, x, v, horizon_));  // warm-started as line 4
    } else {
      p.branch = Branch::kNominal;
      record.dsm = dsm_.evaluate(trajectory_.states.back(), to_reference(v_));  // line 10: Δ(ξ(N|k), v(k−1))
      const double dsm_plus = std::max(record.dsm.value, 0.0);
      p.guess = steering_.guess(v_, r, dsm_plus, kappa_);  // lines 11-18
      record.static_iterations = p.guess.iterations;
      kappa_ = p.guess.kappa;
      if (p.guess.admissible) {  // line 19
        p.v = p.guess.v;
        out.request = request(k, x, to_reference(p.v), trajectory_);  // line 20
      } else {
        record.decision = Decision::kStaticInadmissible;
        record.reason = "no v in V_delta after l_bar tries";
        out.input = fall_back(x, record);  // lines 37-40
      }
    }
    p.asked = Clock::now();
    if (out.request) pending_ = std::move(p);
    else close(record, p, p.asked);
    return out;
  }

  // From the NMPC's reply to begin()'s request on: lines 5-8, 21-35, or the degraded mode's rest.
  Input finish(const Reply& reply, StepRecord& record) override {
    if (!pending_) throw std::logic_error("FgNmpc::finish without a request from begin()");
    const auto resumed = Clock::now();
    const Pending p = std::move(*pending_);
    pending_.reset();
    record.solver_iterations = reply.sqp_iterations;
    psc_backup_ = false;
    Input u;
    switch (p.branch) {
      case Branch::kInitial:
        u = finish_initial(p, reply, record);
        break;
      case Branch::kNominal:
        u = finish_nominal(p, reply, record);
        break;
      case Branch::kDegraded:
        u = finish_degraded(p, reply, record);
        break;
    }
    close(record, p, resumed);
    return u;
  }

  // The POSS backup from x(k+1) on; none in the degraded mode, whose backup is the PSC (29) under v.
  const Trajectory<Model>* backup() const override { return pending_ || psc_backup_ ? nullptr : &trajectory_; }

 private:
  Reference to_reference(const Eigen::Vector3d& p) const {
    return law_->model().continuous().reference_from_position(p);
  }

  // Beyond the paper, with line 23: how far the NMPC's ξ (from x(k), its first interval flown now)
  // and the POSS candidate (flown on under the backup) stay inside X between their nodes (>= 0: inside).
  // Accepted from kBetweenNodesTolerance on: the Hermite cubic's own error over the flight envelope,
  // 2.9e-4 m/s at most in trajectory_bounds_test, with room to spare.
  static constexpr double kBetweenNodesTolerance = 1e-3;
  bool inside_between_nodes(const Trajectory<Model>& solution, const Trajectory<Model>& candidate,
                            double* margin) const {
    // The candidate (POSS (16)-(17)) is ξ's intervals 1..N−1 and one PSC step: only that step is new.
    *margin = std::min(inter_sample_state_margin(law_->model(), solution),
                       inter_sample_state_margin(law_->model(), candidate, candidate.horizon() - 1));
    return *margin >= kBetweenNodesTolerance;
  }

  // Beyond the paper, with line 23: the NMPC's nodes ξ(1..N|k) inside the known region, which the
  // DSM checks from ξᶜ(N|k+1) on (no region: always).
  bool inside_known_region(const Trajectory<Model>& solution) const {
    if (!dsm_.has_known_region()) return true;
    const auto& plant = law_->model().continuous();
    return std::all_of(solution.states.begin() + 1, solution.states.end(),
                       [&](const State& s) { return dsm_.region_margin(plant.position(s)) >= 0.0; });
  }

  // Beyond the paper, with line 23: the NMPC's nodes ξ(1..N|k) keep the robustness margin to every
  // obstacle (to kNodeMarginTolerance). The OCP's obstacle rows are softened by slacks (28), so a
  // solution may cut into the margin, or through it (0.3 mm into an ellipse with N = 20); the
  // margin at the nodes is what covers the path between them.
  static constexpr double kNodeMarginTolerance = 1e-3;
  bool clear_of_obstacles(const Trajectory<Model>& solution) const {
    if (map_->size() == 0) return true;
    const auto& plant = law_->model().continuous();
    return std::all_of(solution.states.begin() + 1, solution.states.end(), [&](const State& s) {
      return map_->min_distance(plant.position(s)) >= obstacle_margin_ - kNodeMarginTolerance;
    });
  }

  // Whether this step runs in the degraded mode: enough consecutive failures, and the PSC from x(k)
  // under v(k−1) proven safe (record.dsm = Δ(x(k), v(k−1)) >= 0); until then the POSS backup flies.
  bool degraded(const State& x, StepRecord& record) {
    if (degraded_after_ <= 0 || failures_ < degraded_after_) return false;
    record.dsm = dsm_.evaluate(x, to_reference(v_));
    return record.dsm.value >= 0.0;
  }

  // Lines 21-23 for the NMPC's solution under v: the POSS candidate, its DSM (in the record), and
  // whether it passes: Δ(ξᶜ(N|k+1), v) >= 0 and inside X between the nodes (`between_nodes`: the margin).
  bool passes_line_23(const Trajectory<Model>& solution, const Reference& v, StepRecord& record,
                      Trajectory<Model>* candidate, double* between_nodes) const {
    *candidate = poss(solution, *law_, v);                              // lines 21-22
    record.dsm_candidate = dsm_.evaluate(candidate->states.back(), v);  // line 23
    record.candidate_evaluated = true;
    const bool inside = inside_between_nodes(solution, *candidate, between_nodes);
    return record.dsm_candidate.value >= 0.0 && inside && inside_known_region(solution) && clear_of_obstacles(solution);
  }

  // Which part of Algorithm 1 a step between begin() and finish() is in.
  enum class Branch { kInitial, kNominal, kDegraded };
  struct Pending {
    Branch branch = Branch::kNominal;
    State x = State::Zero();                      // x(k)
    Eigen::Vector3d v = Eigen::Vector3d::Zero();  // the v(k) the NMPC was asked for
    ReferenceGuess guess;                         // lines 12-18 (not at k = 0)
    Clock::time_point started, asked;             // begin() entered; the request made
  };

  // Lines 5-8. The paper starts at rest (x(0) = m_x(v(0))), where the PSC rollout is safe and the
  // first NMPC solution is applied unchecked. Beyond the paper: a governor (re)started in flight
  // starts from any x(0), so the first solution must pass line 23 like any other; else the PSC
  // rollout from x(0) is the backup, proven safe when Δ(x(0), v(0)) >= 0 (ERG+PSC's line 23, N = 0).
  Input finish_initial(const Pending& p, const Reply& reply, StepRecord& record) {
    const Reference v = to_reference(p.v);
    record.decision = Decision::kInit;
    kappa_ = schedule_.initial;  // line 8
    failures_ = reply.solved ? 0 : 1;
    std::string why = "initial NMPC solve failed: " + reply.reason;
    if (reply.solved) {
      Trajectory<Model> candidate;
      double between_nodes = 0.0;
      if (passes_line_23(reply.solution, v, record, &candidate, &between_nodes)) {
        trajectory_ = std::move(candidate);  // lines 6-7
        record.source = CommandSource::kNmpc;
        record.reason = "v(0) = m_x^-1(x(0))";
        return reply.solution.inputs.front();  // line 5
      }
      why = "initial candidate fails line 23: " + rejection(reply.solution, record, between_nodes);
    }
    record.dsm = dsm_.evaluate(p.x, v);  // Δ(x(0), v(0)): whether the PSC rollout is safe
    trajectory_ = psc_rollout(*law_, p.x, v, horizon_);
    const Input u = fallback_input(p.x);
    trajectory_ = poss(trajectory_, *law_, v);
    record.source = CommandSource::kFallback;
    record.reason = record.dsm.value >= 0.0
                        ? why
                        : why + "; x(0) not proven safe: PSC DSM " + std::to_string(record.dsm.value) + " < 0";
    return u;
  }

  // Why a solved candidate failed passes_line_23, first failing check first.
  std::string rejection(const Trajectory<Model>& solution, const StepRecord& record, double between_nodes) const {
    if (record.dsm_candidate.value < 0.0) return "candidate DSM " + std::to_string(record.dsm_candidate.value) + " < 0";
    if (between_nodes < kBetweenNodesTolerance)
      return "candidate xi between its nodes: margin " + std::to_string(between_nodes) + " to a state bound < " +
             std::to_string(kBetweenNodesTolerance);
    if (!clear_of_obstacles(solution)) return "candidate xi within the obstacle margin at a node";
    return "candidate xi leaves the known region";
  }

  // Lines 21-35.
  Input finish_nominal(const Pending& p, const Reply& reply, StepRecord& record) {
    const Reference v = to_reference(p.v);
    if (reply.solved) {
      Trajectory<Model> candidate;
      double between_nodes = 0.0;
      failures_ = 0;
      if (passes_line_23(reply.solution, v, record, &candidate, &between_nodes)) {
        v_ = p.v;                            // line 25
        trajectory_ = std::move(candidate);  // lines 27-28
        kappa_ = schedule_.grow(kappa_);     // line 29
        record.decision = Decision::kApplied;
        record.source = CommandSource::kNmpc;
        return reply.solution.inputs.front();  // line 26
      }
      record.decision = Decision::kDynamicCheckFailed;
      record.reason = rejection(reply.solution, record, between_nodes);
    } else {
      record.decision = Decision::kSolverFailed;
      record.reason = reply.reason;
      ++failures_;
    }
    kappa_ = schedule_.shrink(kappa_);  // line 35
    return fall_back(p.x, record);      // lines 31-34
  }

  // Lines 31-34 and 37-40: v(k) = v(k−1), the POSS backup.
  Input fall_back(const State& x, StepRecord& record) {
    const Input u = fallback_input(x);
    trajectory_ = poss(trajectory_, *law_, to_reference(v_));
    psc_backup_ = false;
    record.source = CommandSource::kFallback;
    return u;
  }

  // The record's v, κ and times, the step's work split into the governor's and the wait for the NMPC.
  void close(StepRecord& record, const Pending& p, Clock::time_point resumed) const {
    record.v = v_;
    record.kappa = kappa_;
    record.controller_seconds = std::chrono::duration<double>(resumed - p.asked).count();
    record.governor_seconds = std::chrono::duration<double>(Clock::now() - resumed + (p.asked - p.started)).count();
  }

  // The degraded mode's rest, record.dsm = Δ(x(k), v(k−1)) >= 0 from begin(): the NMPC's answer for
  // the guess is applied if it solved and passes line 23; else v moves by ERG+PSC's line 23 with
  // N = 0 and the PSC (29) is the command.
  Input finish_degraded(const Pending& p, const Reply& reply, StepRecord& record) {
    const Reference v = to_reference(p.v);
    const ReferenceGuess& guess = p.guess;
    std::string why = reply.reason;
    if (reply.solved) {
      Trajectory<Model> candidate;
      double between_nodes = 0.0;
      if (passes_line_23(reply.solution, v, record, &candidate, &between_nodes)) {  // lines 24-29: the NMPC is back
        v_ = p.v;
        kappa_ = schedule_.grow(guess.kappa);
        trajectory_ = std::move(candidate);
        failures_ = 0;
        record.decision = Decision::kApplied;
        record.source = CommandSource::kNmpc;
        record.reason = "NMPC back after degraded mode";
        return reply.solution.inputs.front();
      }
      why = rejection(reply.solution, record, between_nodes);
    }
    if (!guess.admissible) {  // lines 36-40
      kappa_ = guess.kappa;
      record.decision = Decision::kStaticInadmissible;
      record.reason = "degraded: no v in V_delta after l_bar tries; " + why;
    } else if ((guess.v - v_).norm() == 0.0) {
      kappa_ = guess.kappa;
      record.decision = Decision::kHeld;
      record.reason = "degraded: v held; " + why;
    } else {
      const DsmParts erg = dsm_.evaluate(p.x, v);  // line 23 with N = 0 (ERG+PSC)
      if (!record.candidate_evaluated) record.dsm_candidate = erg;
      record.candidate_evaluated = true;
      if (erg.value >= 0.0) {
        v_ = guess.v;
        kappa_ = schedule_.grow(guess.kappa);  // line 29
        record.decision = Decision::kApplied;
        record.reason = "degraded: ERG+PSC; " + why;
      } else {
        kappa_ = schedule_.shrink(guess.kappa);  // line 35
        record.decision = Decision::kDynamicCheckFailed;
        record.reason = "degraded: candidate DSM < 0; " + why;
      }
    }
    record.source = CommandSource::kPsc;
    psc_backup_ = true;
    const Reference v_applied = to_reference(v_);
    trajectory_ = psc_rollout(*law_, p.x, v_applied, horizon_);  // the backup the NMPC's return starts from
    return (*law_)(p.x, v_applied);                              // (29), saturated
  }

  // Lines 32 / 38: u = μ(0|k) + K(ξ(0|k) − x(k)), saturated to the input bounds.
  Input fallback_input(const State& x) const {
    const auto& plant = law_->model().continuous();
    const Input u = trajectory_.inputs.front() + law_->gain() * (trajectory_.states.front() - x);
    return u.cwiseMax(plant.input_lower()).cwiseMin(plant.input_upper());
  }

  nmpc::NmpcRequest<Model> request(int k, const State& x, const Reference& v, const Trajectory<Model>& warm) const {
    nmpc::NmpcRequest<Model> request;
    request.seq = k;
    request.x = x;
    request.v = v;
    request.warm_start = warm;
    request.deadline = budget_ == Clock::duration::max() ? Clock::time_point::max() : Clock::now() + budget_;
    return request;
  }

  const TerminalLaw<Model>* law_;
  const geometry::ObstacleMap* map_;
  double obstacle_margin_;
  KappaSchedule schedule_;
  DynamicSafetyMargin<Model> dsm_;
  ReferenceSteering<Model> steering_;
  nmpc::NmpcClient<Model>* client_;
  int horizon_;
  Clock::duration budget_;
  Eigen::Vector3d v_ = Eigen::Vector3d::Zero();
  double kappa_ = 1.0;
  bool first_ = true;
  int degraded_after_ = 0;          // 0: no degraded mode
  int failures_ = 0;                // consecutive solver failures
  Trajectory<Model> trajectory_;    // ξ(·|k), μ(·|k): the POSS backup
  bool psc_backup_ = false;         // the last step ran in the degraded mode: trajectory_ is its warm start
  std::optional<Pending> pending_;  // between begin() and finish()
};

// The NMPC alone, v = r (the paper's "pure NMPC"): it applies the solver's first input whatever the
// solver's status (as an ungoverned NMPC would), or the shifted previous plan if no solution exists.
template <class Model>
class UngovernedNmpc final : public Controller<Model> {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Reference = typename Model::Reference;
  using Reply = nmpc::NmpcReply<Model>;

  UngovernedNmpc(const TerminalLaw<Model>& law, nmpc::NmpcClient<Model>& client, int horizon)
      : law_(&law), client_(&client), horizon_(horizon) {}

  void reset(const State& x0) override {
    first_ = true;
    pending_.reset();
    (void)x0;
  }

  Input step(int k, const State& x, const Eigen::Vector3d& r, StepRecord& record) override {
    return finish(client_->solve(*begin(k, x, r, record).request), record);
  }

  StepStart<Model> begin(int k, const State& x, const Eigen::Vector3d& r, StepRecord& record) override {
    if (pending_) throw std::logic_error("UngovernedNmpc::begin: the step before was not finished");
    const Reference v = law_->model().continuous().reference_from_position(r);
    record.k = k;
    record.r = r;
    record.v = r;
    record.decision = Decision::kUngoverned;
    if (first_) plan_ = psc_rollout(*law_, x, v, horizon_);
    first_ = false;
    StepStart<Model> out;
    out.request.emplace();
    out.request->seq = k;
    out.request->x = x;
    out.request->v = v;
    out.request->warm_start = plan_;
    pending_ = v;
    return out;
  }

  Input finish(const Reply& reply, StepRecord& record) override {
    if (!pending_) throw std::logic_error("UngovernedNmpc::finish without a request from begin()");
    const Reference v = *pending_;
    pending_.reset();
    const auto& plant = law_->model().continuous();
    record.solver_iterations = reply.sqp_iterations;
    record.controller_seconds = reply.solve_seconds;
    bool usable = reply.status != nmpc::SqpStatus::kNonFiniteInput && reply.status != nmpc::SqpStatus::kQpFailure &&
                  reply.solution.horizon() == horizon_;
    for (const auto& s : reply.solution.states) usable = usable && s.allFinite();
    Input u;
    if (usable) {
      u = reply.solution.inputs.front().cwiseMax(plant.input_lower()).cwiseMin(plant.input_upper());
      plan_ = poss(reply.solution, *law_, v);
      record.source = CommandSource::kNmpc;
      record.reason = reply.solved ? "" : reply.reason;
    } else {
      u = plan_.inputs.front();
      plan_ = poss(plan_, *law_, v);
      record.source = CommandSource::kFallback;
      record.reason = reply.reason;
    }
    return u;
  }

 private:
  const TerminalLaw<Model>* law_;
  nmpc::NmpcClient<Model>* client_;
  int horizon_;
  bool first_ = true;
  Trajectory<Model> plan_;            // the shifted previous solution: the warm start
  std::optional<Reference> pending_;  // between begin() and finish(): the v = r asked for
};

}  // namespace fg::control
