#pragma once
// SQP for the OCP (Appendix A): QPs (32) solved by the structured interior-point solver, the update
// (37) with a backtracking line search on the exact ℓ1 penalty merit function
// φ(w) = J(w) + ν (‖ξ_0 − x(k)‖₁ + Σ ‖f(ξ_i, μ_i) − ξ_{i+1}‖₁) ([39, Algorithm 6.7]; Nocedal & Wright
// Alg. 18.3), ν above the largest costate, Armijo condition, halving α. Beyond Appendix A, each
// for a measured reason (docs/QP-NOTES.md, "The SQP"; docs/RESULTS.md has the numbers):
//  - the QPs hold the dynamics' curvature weighted by the last costates (SqpSettings::exact_hessian):
//    with Gauss-Newton the SQP converged only linearly (rate 0.5-0.7, the ignored curvature weighted
//    by costates ~1e4 dominating R), and at N = 40 a fifth of the Fig. 3 solves ran out of iterations;
//  - a full step the merit rejects gets one second-order correction (N&W Alg. 18.3, (18.23)) before
//    backtracking: the dynamics' curvature makes the full Newton step raise ‖c‖₁ (Maratos);
//  - the exact Hessian is damped (Levenberg-Marquardt) after a step it could not take whole: far from
//    a solution its curvature is small along some directions and its steps overshoot;
//  - a QP that fails from the warm start δ = 0 is solved again from the solver's cold start.
#include "common/control/nmpc/ocp.h"
#include "common/control/qp/ipm_solver.h"

#include <chrono>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace fg::control::nmpc {

enum class SqpStatus { kConverged, kIterationLimit, kQpFailure, kLineSearchFailure, kNonFiniteInput, kDeadline };
const char* to_string(SqpStatus status);

struct SqpSettings {
  int max_iterations = 15;     // SQP iterations (paper: 15)
  int max_qp_iterations = 25;  // per QP (paper: 25)
  // Interior-point iterations of all the QPs of one solve (beyond the paper, whose limits are the two
  // above): with the corrections and restarts a solve may hold two QPs per iteration, and one that
  // failed took 222 iterations and 30 ms at N = 60. Measured: converged Fig. 3 solves at N = 60 used
  // 124 at most, and 150 leaves the share converged unchanged at every N (docs/QP-NOTES.md).
  int max_total_qp_iterations = 150;
  // Converged when the relative KKT residual of the NLP <= kkt_tolerance ... (with the curvature the
  // residual at convergence is typically 1e-10: the last step is superlinear).
  double kkt_tolerance = 1e-5;
  double dynamics_tolerance = 1e-8;  // ... and the equality violation (ℓ1) <= this
  double armijo = 1e-4;
  double min_step = 1.0 / 1024.0;
  double penalty_margin = 1.0;  // ν = max(ν, ‖y‖∞ + margin)
  bool trace = false;           // fill SqpResult::trace (the convergence benchmark)
  // From the second iteration on, the QP's Hessian holds the dynamics' curvature weighted by the
  // last QP's costates (Ocp::linearize); false: Appendix A's Gauss-Newton Hessian throughout.
  bool exact_hessian = true;
  // A full step that fails the Armijo test is corrected once: the QP again with the dynamics' rows
  // shifted by their values at the full step (N&W (18.23)), its step tried whole.
  bool second_order_correction = true;
  // Levenberg-Marquardt damping μ of the exact Hessian: min(μ, r²) times (1 + its largest entry) is
  // added to its diagonal at each stage, r the last relative KKT residual. μ becomes
  // max(4μ, damping) after an exact step that was shortened, μ/2 after one taken whole (0 below
  // damping_floor); it starts at 0 in each solve. 0: no damping.
  double damping = 1e-2;
  double damping_floor = 1e-5;
  // A QP that fails from the warm start δ = 0 is solved again from the QP solver's cold start.
  bool qp_cold_restart = true;
};

// One SQP iteration, as the convergence benchmark reads it (SqpSettings::trace).
struct SqpIteration {
  double kkt_residual = 0.0;        // at the iterate, before the step
  double dynamics_violation = 0.0;  // ℓ1, at the iterate
  double constraint_violation = 0.0;
  double merit = 0.0;    // φ at the iterate, with this iteration's ν
  double slope = 0.0;    // Dφ along the QP step
  double penalty = 0.0;  // ν
  double step = 0.0;     // α taken (0: none, the last iteration)
  int qp_iterations = 0;
  int active_soft_rows = 0;  // soft rows with a positive slack in the QP's solution
  int active_bounds = 0;     // input bounds the QP's solution holds at the bound
  const char* hessian = "";  // the QP's Hessian: exact, projected or gauss-newton
  double damping = 0.0;      // min(μ, r²), the damping factor on the exact Hessian's diagonal
  bool corrected = false;    // the step taken is the second-order correction's
};

template <class Model>
struct SqpResult {
  SqpStatus status = SqpStatus::kNonFiniteInput;
  Trajectory<Model> trajectory;  // ξ*, μ* (the last iterate)
  int iterations = 0;            // SQP iterations
  int qp_iterations = 0;         // summed over the QPs
  double objective = 0.0;
  // ‖∇L‖∞ / max(1, ‖∇J‖∞, ‖Jᵀλ‖∞) of the NLP at the returned point, with the multipliers of the QP
  // solved there (at δ = 0 the QP's KKT system is the NLP's).
  double kkt_residual = 0.0;
  double dynamics_violation = 0.0;
  double constraint_violation = 0.0;  // max soft-row value (> 0: a slack is in use)
  std::string detail;
  std::vector<SqpIteration> trace;  // SqpSettings::trace
};

template <class Model>
class SqpSolver {
 public:
  static constexpr int NX = Model::kStates;
  static constexpr int NU = Model::kInputs;
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Reference = typename Model::Reference;
  using Clock = std::chrono::steady_clock;

  SqpSolver(const Ocp<Model>& ocp, const SqpSettings& settings) : ocp_(&ocp), settings_(settings) {}

  const SqpSettings& settings() const { return settings_; }

  // Solves OCP(x, v) from the warm start (N inputs, N + 1 states; the POSS trajectory).
  SqpResult<Model> solve(const State& x, const Reference& v, const Trajectory<Model>& warm,
                         const geometry::ObstacleMap& map, Clock::time_point deadline = Clock::time_point::max()) {
    SqpResult<Model> out;
    const int n = ocp_->horizon();
    out.trajectory = warm;
    if (!x.allFinite() || !v.allFinite() || warm.horizon() != n || static_cast<int>(warm.states.size()) != n + 1) {
      out.status = SqpStatus::kNonFiniteInput;
      out.detail = "state, reference or warm start is not finite or has the wrong horizon";
      return out;
    }
    for (const auto& s : warm.states)
      if (!s.allFinite()) return fail(out, SqpStatus::kNonFiniteInput, "warm start has non-finite states");
    for (const auto& u : warm.inputs)
      if (!u.allFinite()) return fail(out, SqpStatus::kNonFiniteInput, "warm start has non-finite inputs");
    // Inputs outside the bounds make the QP's box infeasible for δμ = 0: clip them first.
    for (auto& u : out.trajectory.inputs) u = u.cwiseMax(ocp_->input_lower()).cwiseMin(ocp_->input_upper());

    const qp::Dimensions dims = ocp_->dimensions(map);
    if (!qp_ || qp_->dimensions() != dims) {
      qp::Settings qs;
      qs.max_iterations = settings_.max_qp_iterations;
      qp_ = std::make_unique<qp::IpmSolver<NX, NU>>(dims, qs);
      problem_ = std::make_unique<qp::Problem<NX, NU>>(dims);
      solution_ = qp::Solution<NX, NU>(dims);
      correction_ = qp::Solution<NX, NU>(dims);
      zero_states_.assign(static_cast<std::size_t>(n) + 1, qp::Vec<NX>::Zero());
      zero_inputs_.assign(static_cast<std::size_t>(n), qp::Vec<NU>::Zero());
    }
    qp_->settings().max_iterations = settings_.max_qp_iterations;
    double penalty = 0.0;
    Trajectory<Model>& w = out.trajectory;
    Trajectory<Model> trial = w;
    bool have_costates = false;  // the first QP has none yet: Gauss-Newton
    damping_ = 0.0;
    for (int it = 1; it <= settings_.max_iterations; ++it) {
      if (Clock::now() > deadline) return fail(out, SqpStatus::kDeadline, "deadline passed");
      if (out.qp_iterations >= settings_.max_total_qp_iterations) {
        out.detail = "the QP iteration budget is spent";
        break;
      }
      out.iterations = it;
      const double violation = ocp_->dynamics_violation(w, x);
      // The QP's Hessian, best first (beyond Appendix A, which has Gauss-Newton only): the exact
      // Lagrangian's (Newton: superlinear near a solution, but the QP may be non-convex and fail, or
      // its step may not descend), its projection onto the PSD cone, then Gauss-Newton.
      std::string why_not;
      bool stepped = false;
      for (const Hessian hessian : {Hessian::kExact, Hessian::kProjected, Hessian::kGaussNewton}) {
        if (hessian != Hessian::kGaussNewton && !have_costates) continue;
        ocp_->linearize(w, x, v, map, problem_.get(), hessian == Hessian::kGaussNewton ? nullptr : &costates_,
                        hessian == Hessian::kExact ? Ocp<Model>::Curvature::kExact : Ocp<Model>::Curvature::kProjected);
        const double damped = hessian == Hessian::kExact ? damp(out.kkt_residual) : 0.0;
        const qp::Status qs = solve_qp(&solution_, &out, hessian != Hessian::kExact);
        if (!usable(qs, solution_)) {
          why_not = std::string("QP ") + qp::to_string(qs);
          continue;
        }
        out.kkt_residual = kkt_residual();
        if (settings_.trace) out.trace.push_back(traced(w, violation, map, hessian));
        if (out.kkt_residual <= settings_.kkt_tolerance && violation <= settings_.dynamics_tolerance) {
          finish(out, x, v, map);
          out.status = SqpStatus::kConverged;
          return out;
        }
        double costate = 0.0;
        for (const auto& y : solution_.y) costate = std::max(costate, y.template lpNorm<Eigen::Infinity>());
        const double nu = std::max(penalty, costate + settings_.penalty_margin);
        // Merit φ and its directional derivative along the QP step: Dφ = ∇Jᵀd − ν c(w) (N&W (18.29)),
        // with ∇Jᵀd from the QP's linear terms (they are the exact gradient of J at w).
        const double merit0 = ocp_->objective(w, v, map) + nu * violation;
        double slope = 0.0;
        for (int i = 0; i < n; ++i) {
          const auto& st = problem_->stages[static_cast<std::size_t>(i)];
          slope +=
              st.q.dot(solution_.x[static_cast<std::size_t>(i)]) + st.r.dot(solution_.u[static_cast<std::size_t>(i)]);
        }
        slope += problem_->terminal.q.dot(solution_.x.back());
        slope += slack_slope();
        slope -= nu * violation;
        if (hessian == Hessian::kExact && !(slope < 0.0)) {  // a non-convex QP's step that does not descend
          why_not = "the exact Hessian's step does not descend";
          continue;
        }
        // Armijo's test on φ at w + α d, d the QP's step (37); `violation_at`: ‖c‖₁ there.
        const auto sufficient = [&](const Trajectory<Model>& t, double alpha, double* violation_at = nullptr) {
          const double violation_t = ocp_->dynamics_violation(t, x);
          if (violation_at) *violation_at = violation_t;
          const double merit = ocp_->objective(t, v, map) + nu * violation_t;
          return std::isfinite(merit) && merit <= merit0 + settings_.armijo * alpha * std::min(slope, 0.0);
        };
        double alpha = 1.0;
        step_to(w, solution_, alpha, &trial);
        double full_step_violation = 0.0;
        bool accepted = sufficient(trial, alpha, &full_step_violation);
        bool corrected = false;
        // The correction only where the full step raised the dynamics' violation (N&W Alg. 18.3): the
        // Maratos case it is for; elsewhere its QP would be time spent for nothing.
        if (!accepted && settings_.second_order_correction && full_step_violation > violation &&
            correct(w, &trial, &out) && sufficient(trial, 1.0)) {
          accepted = corrected = true;
          std::swap(solution_, correction_);  // the step's QP: its multipliers are the new estimate
        }
        while (!accepted && (alpha *= 0.5) >= settings_.min_step) {
          step_to(w, solution_, alpha, &trial);
          accepted = sufficient(trial, alpha);
        }
        if (settings_.trace) {
          out.trace.back().merit = merit0;
          out.trace.back().slope = slope;
          out.trace.back().penalty = nu;
          out.trace.back().step = accepted ? alpha : 0.0;
          out.trace.back().corrected = corrected;
          out.trace.back().damping = damped;
        }
        if (!accepted) {
          why_not = "no sufficient decrease of the merit function";
          continue;
        }
        if (hessian == Hessian::kExact && settings_.damping > 0.0)  // Levenberg-Marquardt's update of μ
          damping_ = alpha < 1.0 ? std::max(4.0 * damping_, settings_.damping)
                                 : (damping_ / 2.0 < settings_.damping_floor ? 0.0 : damping_ / 2.0);
        penalty = nu;
        std::swap(w.states, trial.states);
        std::swap(w.inputs, trial.inputs);
        if (settings_
                .exact_hessian) {  // the QP's costates of f(ξ_i, μ_i) − ξ_{i+1}: the multipliers at the new iterate
          costates_.resize(static_cast<std::size_t>(n));
          for (int i = 0; i < n; ++i)
            costates_[static_cast<std::size_t>(i)] = solution_.y[static_cast<std::size_t>(i) + 1];
          have_costates = true;
        }
        stepped = true;
        break;
      }
      if (!stepped)
        return fail(out, why_not.rfind("QP ", 0) == 0 ? SqpStatus::kQpFailure : SqpStatus::kLineSearchFailure, why_not);
    }
    ocp_->linearize(w, x, v, map, problem_.get());  // the residual at the last iterate, with the last multipliers
    out.kkt_residual = kkt_residual();
    finish(out, x, v, map);
    out.status = SqpStatus::kIterationLimit;
    return out;
  }

 private:
  enum class Hessian { kExact, kProjected, kGaussNewton };

  // A QP stopped at its iteration limit still gives a usable direction if it is nearly solved.
  // (An infeasible QP can look stationary at its limit: its rows and gap must be small too.)
  static bool usable(qp::Status qs, const qp::Solution<NX, NU>& solution) {
    if (qs == qp::Status::kSolved) return true;
    const auto& res = solution.residuals;
    return qs == qp::Status::kMaxIterations && res.stationarity < 1e-4 && res.dynamics < 1e-6 &&
           res.inequality < 1e-6 && res.complementarity < 1e-4;
  }

  // The QP held in problem_, warm started at δ = 0: the iterate is the best guess of the solution
  // (measured here: 14-17 interior-point iterations instead of 22-80 from the solver's cold start).
  // Where that start fails and `may_restart`, the cold start (measured: a warm start that stalled on
  // complementarity at 25 iterations, and still at 100, solved cold in 14). Not for the exact
  // Hessian's QP, which fails where it is not convex (the projection is next), nor for the
  // correction's, which is optional: their restarts were time spent for nothing.
  qp::Status solve_qp(qp::Solution<NX, NU>* solution, SqpResult<Model>* out, bool may_restart) {
    qp::Status qs = qp_->solve(*problem_, zero_states_, zero_inputs_, solution);
    out->qp_iterations += solution->iterations;
    if (!usable(qs, *solution) && may_restart && settings_.qp_cold_restart) {
      qs = qp_->solve(*problem_, solution);
      out->qp_iterations += solution->iterations;
    }
    return qs;
  }

  // Levenberg-Marquardt: min(μ, r²) (1 + max |H_i|) on the diagonal of each stage's exact Hessian
  // H_i, r the last relative KKT residual: near a solution the damping vanishes faster than the
  // residual, so that the last steps stay Newton's (superlinear; Yamashita & Fukushima's rule).
  double damp(double residual) {  // the factor applied, min(μ, r²)
    const double mu = std::min(damping_, residual * residual);
    if (!(mu > 0.0)) return 0.0;
    for (auto& st : problem_->stages) {
      const double scale = 1.0 + std::max(st.Q.cwiseAbs().maxCoeff(), st.R.cwiseAbs().maxCoeff());
      st.Q.diagonal().array() += mu * scale;
      st.R.diagonal().array() += mu * scale;
    }
    return mu;
  }

  // (37): t = w + α d, d the step of `step`.
  static void step_to(const Trajectory<Model>& w, const qp::Solution<NX, NU>& step, double alpha,
                      Trajectory<Model>* t) {
    for (std::size_t i = 0; i < w.states.size(); ++i) t->states[i] = w.states[i] + alpha * step.x[i];
    for (std::size_t i = 0; i < w.inputs.size(); ++i) t->inputs[i] = w.inputs[i] + alpha * step.u[i];
  }

  // Second-order correction (N&W (18.23)): the QP again with each dynamics row's offset
  // c_i(w) = f(ξ_i, μ_i) − ξ_{i+1} raised by its value c_i(w + d) at the full step `full` (so that
  // J d̂ + c(w + d) − J d = 0), same Hessian and gradient; `full` becomes w + d̂. False when that QP
  // is not usable. The rows' offsets are restored either way.
  // ((32b) is linear: ξ_0 = x(k) holds at the full step already.)
  bool correct(const Trajectory<Model>& w, Trajectory<Model>* full, SqpResult<Model>* out) {
    const int n = ocp_->horizon();
    offsets_.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      auto& st = problem_->stages[k];
      offsets_[k] = st.d;
      st.d += ocp_->law().model().step(full->states[k], full->inputs[k]) - full->states[k + 1];
    }
    const qp::Status qs = solve_qp(&correction_, out, false);
    for (int i = 0; i < n; ++i) problem_->stages[static_cast<std::size_t>(i)].d = offsets_[static_cast<std::size_t>(i)];
    if (!usable(qs, correction_)) return false;
    step_to(w, correction_, 1.0, full);
    return true;
  }

  // An iteration's figures at iterate w, after its QP (SqpSettings::trace); the line search adds its own.
  SqpIteration traced(const Trajectory<Model>& w, double violation, const geometry::ObstacleMap& map,
                      Hessian hessian) const {
    SqpIteration it;
    it.hessian = hessian == Hessian::kExact ? "exact" : hessian == Hessian::kProjected ? "projected" : "gauss-newton";
    it.kkt_residual = kkt_residual();
    it.dynamics_violation = violation;
    it.constraint_violation = ocp_->constraint_violation(w, map);
    it.qp_iterations = solution_.iterations;
    constexpr double kActive = 1e-8;
    for (const auto& s : solution_.s) it.active_soft_rows += static_cast<int>((s.array() > kActive).count());
    for (std::size_t i = 0; i < solution_.u.size(); ++i) {
      const auto& st = problem_->stages[i];
      it.active_bounds += static_cast<int>(((solution_.u[i] - st.lb).array() < kActive).count() +
                                           ((st.ub - solution_.u[i]).array() < kActive).count());
    }
    return it;
  }

  // Slack part of ∇Jᵀd: Rs ‖max(g, 0)‖² has gradient 2 Rs max(g, 0) ∇g; ∇g δξ are the QP's rows.
  double slack_slope() const {
    const int n = ocp_->horizon();
    const double rs = ocp_->settings().slack_weight;
    double slope = 0.0;
    for (int i = 0; i < n; ++i) {
      const auto& st = problem_->stages[static_cast<std::size_t>(i)];
      slope += 2.0 * rs * st.c.cwiseMax(0.0).dot(st.E * solution_.x[static_cast<std::size_t>(i)]);
    }
    const auto& t = problem_->terminal;
    slope += 2.0 * rs * t.c.cwiseMax(0.0).dot(t.E * solution_.x.back());
    return slope;
  }

  // Relative stationarity of the NLP's Lagrangian at the point the QP was linearised at, with the
  // QP's multipliers (sign convention of qp_types.h):
  //   ∂L/∂ξ_i = q_i + E_iᵀλ_i − y_i + A_iᵀ y_{i+1} (i >= 1; ξ_0 is fixed by (7b)),
  //   ∂L/∂μ_i = r_i + B_iᵀ y_{i+1} − λ_lb,i + λ_ub,i,   ∂L/∂ξ_N = q_N + E_Nᵀλ_N − y_N.
  double kkt_residual() const {
    const int n = ocp_->horizon();
    const auto& y = solution_.y;
    double residual = 0.0, scale = 1.0;
    auto account = [&](const auto& gradient, const auto& multiplier_terms) {
      residual = std::max(residual, (gradient + multiplier_terms).template lpNorm<Eigen::Infinity>());
      scale = std::max(
          {scale, gradient.template lpNorm<Eigen::Infinity>(), multiplier_terms.template lpNorm<Eigen::Infinity>()});
    };
    for (int i = 0; i < n; ++i) {
      const auto& st = problem_->stages[static_cast<std::size_t>(i)];
      const auto k = static_cast<std::size_t>(i);
      if (i > 0) {
        Eigen::Matrix<double, NX, 1> terms = st.A.transpose() * y[k + 1] - y[k];
        if (st.E.rows() > 0) terms += st.E.transpose() * solution_.lam_soft[k];
        account(st.q, terms);
      }
      const Eigen::Matrix<double, NU, 1> terms =
          st.B.transpose() * y[k + 1] - solution_.lam_lb[k] + solution_.lam_ub[k];
      account(st.r, terms);
    }
    Eigen::Matrix<double, NX, 1> terms = -y.back();
    if (problem_->terminal.E.rows() > 0) terms += problem_->terminal.E.transpose() * solution_.lam_soft.back();
    account(problem_->terminal.q, terms);
    return residual / scale;
  }

  void finish(SqpResult<Model>& out, const State& x, const Reference& v, const geometry::ObstacleMap& map) const {
    out.objective = ocp_->objective(out.trajectory, v, map);
    out.dynamics_violation = ocp_->dynamics_violation(out.trajectory, x);
    out.constraint_violation = ocp_->constraint_violation(out.trajectory, map);
  }

  static SqpResult<Model>& fail(SqpResult<Model>& out, SqpStatus status, std::string detail) {
    out.status = status;
    out.detail = std::move(detail);
    return out;
  }

  const Ocp<Model>* ocp_;
  SqpSettings settings_;
  std::unique_ptr<qp::IpmSolver<NX, NU>> qp_;
  std::unique_ptr<qp::Problem<NX, NU>> problem_;
  qp::Solution<NX, NU> solution_;
  std::vector<qp::Vec<NX>> zero_states_;
  std::vector<qp::Vec<NU>> zero_inputs_;
  std::vector<State> costates_;
  qp::Solution<NX, NU> correction_;  // the second-order correction's QP
  std::vector<State> offsets_;       // the dynamics rows' offsets while correcting
  double damping_ = 0.0;             // μ
};

}  // namespace fg::control::nmpc
