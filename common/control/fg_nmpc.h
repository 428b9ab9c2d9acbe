#pragma once
// Algorithm 1: the combined FG & NMPC laws, line for line, and the ungoverned NMPC baseline (v = r).
// The NMPC is reached only through an NmpcClient (a deadline, or a reason why not).
// Beyond the paper, an optional degraded mode (off unless enabled): after a number of consecutive
// solver failures, and once the PSC prediction from x(k) under v(k−1) is safe (Δ(x(k), v(k−1)) >= 0),
// v moves as in ERG+PSC (erg_psc.h) instead of being frozen, the command is the PSC (29), and the
// backup ξ becomes the PSC rollout; each step still asks the NMPC (warm-started from that rollout),
// whose first solution passing line 23 hands control back.
#include "common/control/controller.h"
#include "common/control/governor/admissibility.h"
#include "common/control/governor/dynamic_safety_margin.h"
#include "common/control/governor/navigation_field.h"
#include "common/control/governor/reference_update.h"
#include "common/control/governor/trajectory_bounds.h"
#include "common/control/nmpc/nmpc_client.h"
#include "common/control/terminal_law.h"

#include <algorithm>
#include <chrono>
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

  // `budget`: the NMPC deadline measured from the request (infinite by default: lockstep).
  FgNmpc(const TerminalLaw<Model>& law, const geometry::ObstacleMap& map, const GovernorTuning& tuning,
         nmpc::NmpcClient<Model>& client, int horizon, Clock::duration budget = Clock::duration::max())
      : law_(&law), map_(&map), tuning_(tuning), schedule_(tuning), dsm_(law, map, tuning), field_(tuning),
        admissible_(law.model(), map, tuning), client_(&client), horizon_(horizon), budget_(budget) {}

  // Degraded mode after `failures` consecutive solver failures (0: never, the paper's Algorithm 1).
  void enable_degraded_mode(int failures) { degraded_after_ = failures; }

  void reset(const State& x0) override {
    first_ = true;
    failures_ = 0;
    const auto& plant = law_->model().continuous();
    v_ = plant.reference_position(plant.reference_of_state(x0));  // line 2
    kappa_ = schedule_.initial;
  }

  Input step(int k, const State& x, const Eigen::Vector3d& r, StepRecord& record) override {
    const auto start = Clock::now();
    double solver_seconds = 0.0;
    record.k = k;
    record.r = r;
    Input u;
    if (first_) {  // lines 1-8
      first_ = false;
      const Reference v = to_reference(v_);  // line 3: v(0) = v(−1)
      const auto reply = solve(k, x, v, psc_rollout(*law_, x, v, horizon_), &solver_seconds, record);  // line 4
      record.decision = Decision::kInit;
      if (reply.solved) {
        u = reply.solution.inputs.front();                   // line 5
        trajectory_ = poss(reply.solution, *law_, v);        // lines 6-7
        record.source = CommandSource::kNmpc;
        record.reason = "v(0) = m_x^-1(x(0))";
      } else {  // the paper assumes this solve succeeds; if not, the PSC rollout is the safe backup
        trajectory_ = psc_rollout(*law_, x, v, horizon_);
        u = fallback_input(x);
        trajectory_ = poss(trajectory_, *law_, v);
        record.source = CommandSource::kFallback;
        record.reason = "initial NMPC solve failed: " + reply.reason;
      }
      kappa_ = schedule_.initial;  // line 8
      failures_ = reply.solved ? 0 : 1;
    } else if (degraded(x, record)) {
      u = degraded_step(k, x, r, &solver_seconds, record);
    } else {
      const Reference v_previous = to_reference(v_);
      record.dsm = dsm_.evaluate(trajectory_.states.back(), v_previous);       // line 10: Δ(ξ(N|k), v(k−1))
      const double dsm_plus = std::max(record.dsm.value, 0.0);
      const Eigen::Vector3d rho = field_.evaluate(v_, r, *map_).total();       // line 11
      const ReferenceGuess guess = guess_reference(v_, r, dsm_plus, rho, kappa_, tuning_, schedule_,  // lines 12-18
                                                   [&](const Eigen::Vector3d& v) { return admissible_.contains(to_reference(v)); });
      record.static_iterations = guess.iterations;
      kappa_ = guess.kappa;
      bool applied = false;
      if (guess.admissible) {  // line 19
        const Reference v = to_reference(guess.v);
        const auto reply = solve(k, x, v, trajectory_, &solver_seconds, record);  // line 20
        if (reply.solved) {
          Trajectory<Model> candidate = poss(reply.solution, *law_, v);         // lines 21-22
          record.dsm_candidate = dsm_.evaluate(candidate.states.back(), v);    // line 23
          record.candidate_evaluated = true;
          double between_nodes = 0.0;
          const bool inside = inside_between_nodes(reply.solution, candidate, &between_nodes);
          if (record.dsm_candidate.value >= 0.0 && inside) {
            v_ = guess.v;                                  // line 25
            u = reply.solution.inputs.front();             // line 26
            trajectory_ = std::move(candidate);            // lines 27-28
            kappa_ = schedule_.grow(kappa_);               // line 29
            record.decision = Decision::kApplied;
            record.source = CommandSource::kNmpc;
            applied = true;
          } else if (record.dsm_candidate.value < 0.0) {
            record.decision = Decision::kDynamicCheckFailed;
            record.reason = "candidate DSM " + std::to_string(record.dsm_candidate.value) + " < 0";
          } else {
            record.decision = Decision::kDynamicCheckFailed;
            record.reason = "candidate xi between its nodes: margin " + std::to_string(between_nodes) +
                            " to a state bound < " + std::to_string(kBetweenNodesTolerance);
          }
          failures_ = 0;
        } else {
          record.decision = Decision::kSolverFailed;
          record.reason = reply.reason;
          ++failures_;
        }
        if (!applied) kappa_ = schedule_.shrink(kappa_);  // line 35
      } else {
        record.decision = Decision::kStaticInadmissible;
        record.reason = "no v in V_delta after l_bar tries";
      }
      if (!applied) {  // lines 31-34 and 37-40: v(k) = v(k−1), the POSS backup
        u = fallback_input(x);
        trajectory_ = poss(trajectory_, *law_, v_previous);
        record.source = CommandSource::kFallback;
      }
    }
    record.v = v_;
    record.kappa = kappa_;
    record.controller_seconds = solver_seconds;
    record.governor_seconds = std::chrono::duration<double>(Clock::now() - start).count() - solver_seconds;
    return u;
  }

  const Trajectory<Model>& backup() const { return trajectory_; }

 private:
  Reference to_reference(const Eigen::Vector3d& p) const { return law_->model().continuous().reference_from_position(p); }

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

  // Whether this step runs in the degraded mode: enough consecutive failures, and the PSC from x(k)
  // under v(k−1) proven safe (record.dsm = Δ(x(k), v(k−1)) >= 0); until then the POSS backup flies.
  bool degraded(const State& x, StepRecord& record) {
    if (degraded_after_ <= 0 || failures_ < degraded_after_) return false;
    record.dsm = dsm_.evaluate(x, to_reference(v_));
    return record.dsm.value >= 0.0;
  }

  // One step of the degraded mode, record.dsm = Δ(x(k), v(k−1)) >= 0 already: lines 11-18 with the
  // DSM from x(k) (ERG+PSC); the NMPC is asked for the guess, warm-started from the PSC rollout
  // (line 4's warm start), and applied if it solves and passes line 23; else v moves by ERG+PSC's
  // line 23 with N = 0 and the PSC (29) is the command.
  Input degraded_step(int k, const State& x, const Eigen::Vector3d& r, double* solver_seconds, StepRecord& record) {
    const double dsm_plus = record.dsm.value;
    const Eigen::Vector3d rho = field_.evaluate(v_, r, *map_).total();  // line 11
    const ReferenceGuess guess = guess_reference(v_, r, dsm_plus, rho, kappa_, tuning_, schedule_,  // lines 12-18
                                                 [&](const Eigen::Vector3d& v) { return admissible_.contains(to_reference(v)); });
    record.static_iterations = guess.iterations;
    const Eigen::Vector3d v_next = guess.admissible ? guess.v : v_;
    const Reference v = to_reference(v_next);
    const auto reply = solve(k, x, v, psc_rollout(*law_, x, v, horizon_), solver_seconds, record);
    if (reply.solved) {
      Trajectory<Model> candidate = poss(reply.solution, *law_, v);  // lines 21-22
      record.dsm_candidate = dsm_.evaluate(candidate.states.back(), v);  // line 23
      record.candidate_evaluated = true;
      double between_nodes = 0.0;
      const bool inside = inside_between_nodes(reply.solution, candidate, &between_nodes);
      if (record.dsm_candidate.value >= 0.0 && inside) {  // lines 24-29: the NMPC is back
        v_ = v_next;
        kappa_ = schedule_.grow(guess.kappa);
        trajectory_ = std::move(candidate);
        failures_ = 0;
        record.decision = Decision::kApplied;
        record.source = CommandSource::kNmpc;
        record.reason = "NMPC back after degraded mode";
        return reply.solution.inputs.front();
      }
    }
    const std::string why = !reply.solved ? reply.reason
                            : record.dsm_candidate.value < 0.0 ? "candidate DSM < 0"
                                                               : "candidate xi too near a state bound between its nodes";
    if (!guess.admissible) {  // lines 36-40
      kappa_ = guess.kappa;
      record.decision = Decision::kStaticInadmissible;
      record.reason = "degraded: no v in V_delta after l_bar tries; " + why;
    } else if ((guess.v - v_).norm() == 0.0) {
      kappa_ = guess.kappa;
      record.decision = Decision::kHeld;
      record.reason = "degraded: v held; " + why;
    } else {
      const DsmParts erg = dsm_.evaluate(x, v);  // line 23 with N = 0 (ERG+PSC)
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
    const Reference v_applied = to_reference(v_);
    trajectory_ = psc_rollout(*law_, x, v_applied, horizon_);  // the backup the NMPC's return starts from
    return (*law_)(x, v_applied);  // (29), saturated
  }

  // Lines 32 / 38: u = μ(0|k) + K(ξ(0|k) − x(k)), saturated to the input bounds.
  Input fallback_input(const State& x) const {
    const auto& plant = law_->model().continuous();
    const Input u = trajectory_.inputs.front() + law_->gain() * (trajectory_.states.front() - x);
    return u.cwiseMax(plant.input_lower()).cwiseMin(plant.input_upper());
  }

  nmpc::NmpcReply<Model> solve(int k, const State& x, const Reference& v, const Trajectory<Model>& warm,
                               double* seconds, StepRecord& record) {
    nmpc::NmpcRequest<Model> request;
    request.seq = k;
    request.x = x;
    request.v = v;
    request.warm_start = warm;
    const auto now = Clock::now();
    request.deadline = budget_ == Clock::duration::max() ? Clock::time_point::max() : now + budget_;
    auto reply = client_->solve(request);
    *seconds += std::chrono::duration<double>(Clock::now() - now).count();
    record.solver_iterations = reply.sqp_iterations;
    return reply;
  }

  const TerminalLaw<Model>* law_;
  const geometry::ObstacleMap* map_;
  GovernorTuning tuning_;
  KappaSchedule schedule_;
  DynamicSafetyMargin<Model> dsm_;
  NavigationField field_;
  StaticAdmissibility<Model> admissible_;
  nmpc::NmpcClient<Model>* client_;
  int horizon_;
  Clock::duration budget_;
  Eigen::Vector3d v_ = Eigen::Vector3d::Zero();
  double kappa_ = 1.0;
  bool first_ = true;
  int degraded_after_ = 0;  // 0: no degraded mode
  int failures_ = 0;        // consecutive solver failures
  Trajectory<Model> trajectory_;  // ξ(·|k), μ(·|k): the POSS backup
};

// The NMPC alone, v = r (the paper's "pure NMPC"): it applies the solver's first input whatever the
// solver's status (as an ungoverned NMPC would), or the shifted previous plan if no solution exists.
template <class Model>
class UngovernedNmpc final : public Controller<Model> {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Reference = typename Model::Reference;

  UngovernedNmpc(const TerminalLaw<Model>& law, nmpc::NmpcClient<Model>& client, int horizon)
      : law_(&law), client_(&client), horizon_(horizon) {}

  void reset(const State& x0) override {
    first_ = true;
    (void)x0;
  }

  Input step(int k, const State& x, const Eigen::Vector3d& r, StepRecord& record) override {
    const auto& plant = law_->model().continuous();
    const Reference v = plant.reference_from_position(r);
    record.k = k;
    record.r = r;
    record.v = r;
    record.decision = Decision::kUngoverned;
    if (first_) plan_ = psc_rollout(*law_, x, v, horizon_);
    first_ = false;
    nmpc::NmpcRequest<Model> request;
    request.seq = k;
    request.x = x;
    request.v = v;
    request.warm_start = plan_;
    const auto reply = client_->solve(request);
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
  Trajectory<Model> plan_;  // the shifted previous solution: the warm start
};

}  // namespace fg::control
