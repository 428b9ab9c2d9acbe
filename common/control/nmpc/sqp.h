#pragma once
// SQP for the OCP (Appendix A): Gauss-Newton QPs (32) solved by the structured interior-point
// solver, the update (37) with a backtracking line search on the exact ℓ1 penalty merit function
// φ(w) = J(w) + ν (‖ξ_0 − x(k)‖₁ + Σ ‖f(ξ_i, μ_i) − ξ_{i+1}‖₁) ([39, Algorithm 6.7]; Nocedal & Wright
// Alg. 18.3), ν above the largest costate, Armijo condition, halving α.
#include "common/control/nmpc/ocp.h"
#include "common/control/qp/ipm_solver.h"

#include <chrono>
#include <memory>
#include <string>
#include <utility>

namespace fg::control::nmpc {

enum class SqpStatus { kConverged, kIterationLimit, kQpFailure, kLineSearchFailure, kNonFiniteInput, kDeadline };
const char* to_string(SqpStatus status);

struct SqpSettings {
  int max_iterations = 15;     // SQP iterations (paper: 15)
  int max_qp_iterations = 25;  // per QP (paper: 25)
  double step_tolerance = 1e-6;      // converged when ‖(δξ, δμ)‖∞ <= this ...
  double dynamics_tolerance = 1e-8;  // ... and the equality violation (ℓ1) <= this
  double armijo = 1e-4;
  double min_step = 1.0 / 1024.0;
  double penalty_margin = 1.0;  // ν = max(ν, ‖y‖∞ + margin)
};

template <class Model>
struct SqpResult {
  SqpStatus status = SqpStatus::kNonFiniteInput;
  Trajectory<Model> trajectory;  // ξ*, μ* (the last iterate)
  int iterations = 0;            // SQP iterations
  int qp_iterations = 0;         // summed over the QPs
  double objective = 0.0;
  double kkt_residual = 0.0;     // ‖∇L‖∞ of the NLP at the returned point (with the last QP's multipliers)
  double dynamics_violation = 0.0;
  double constraint_violation = 0.0;  // max soft-row value (> 0: a slack is in use)
  std::string detail;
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
    }
    qp_->settings().max_iterations = settings_.max_qp_iterations;
    double penalty = 0.0;
    Trajectory<Model>& w = out.trajectory;
    Trajectory<Model> trial = w;
    for (int it = 1; it <= settings_.max_iterations; ++it) {
      if (Clock::now() > deadline) return fail(out, SqpStatus::kDeadline, "deadline passed");
      out.iterations = it;
      ocp_->linearize(w, x, v, map, problem_.get());
      const qp::Status qs = qp_->solve(*problem_, &solution_);
      out.qp_iterations += solution_.iterations;
      if (qs != qp::Status::kSolved) {
        // A QP stopped at its iteration limit still gives a usable direction if it is nearly solved.
        if (!(qs == qp::Status::kMaxIterations && solution_.residuals.stationarity < 1e-4 &&
              solution_.residuals.dynamics < 1e-6))
          return fail(out, SqpStatus::kQpFailure, std::string("QP ") + qp::to_string(qs));
      }
      double step = 0.0, costate = 0.0;
      for (int i = 0; i <= n; ++i) {
        step = std::max(step, solution_.x[static_cast<std::size_t>(i)].template lpNorm<Eigen::Infinity>());
        costate = std::max(costate, solution_.y[static_cast<std::size_t>(i)].template lpNorm<Eigen::Infinity>());
      }
      for (int i = 0; i < n; ++i) step = std::max(step, solution_.u[static_cast<std::size_t>(i)].template lpNorm<Eigen::Infinity>());
      const double violation = ocp_->dynamics_violation(w, x);
      if (step <= settings_.step_tolerance && violation <= settings_.dynamics_tolerance) {
        finish(out, x, v, map);
        out.status = SqpStatus::kConverged;
        return out;
      }
      penalty = std::max(penalty, costate + settings_.penalty_margin);
      // Merit φ and its directional derivative along the QP step: Dφ = ∇Jᵀd − ν c(w) (N&W (18.29)),
      // with ∇Jᵀd from the QP's linear terms (they are the exact gradient of J at w).
      const double merit0 = ocp_->objective(w, v, map) + penalty * violation;
      double slope = 0.0;
      for (int i = 0; i < n; ++i) {
        const auto& st = problem_->stages[static_cast<std::size_t>(i)];
        slope += st.q.dot(solution_.x[static_cast<std::size_t>(i)]) + st.r.dot(solution_.u[static_cast<std::size_t>(i)]);
      }
      slope += problem_->terminal.q.dot(solution_.x.back());
      slope += slack_slope();
      slope -= penalty * violation;
      double alpha = 1.0;
      bool accepted = false;
      while (alpha >= settings_.min_step) {
        for (int i = 0; i <= n; ++i)  // (37)
          trial.states[static_cast<std::size_t>(i)] = w.states[static_cast<std::size_t>(i)] + alpha * solution_.x[static_cast<std::size_t>(i)];
        for (int i = 0; i < n; ++i)
          trial.inputs[static_cast<std::size_t>(i)] = w.inputs[static_cast<std::size_t>(i)] + alpha * solution_.u[static_cast<std::size_t>(i)];
        const double merit = ocp_->objective(trial, v, map) + penalty * ocp_->dynamics_violation(trial, x);
        if (std::isfinite(merit) && merit <= merit0 + settings_.armijo * alpha * std::min(slope, 0.0)) {
          accepted = true;
          break;
        }
        alpha *= 0.5;
      }
      if (!accepted) return fail(out, SqpStatus::kLineSearchFailure, "no sufficient decrease of the merit function");
      std::swap(w.states, trial.states);
      std::swap(w.inputs, trial.inputs);
    }
    finish(out, x, v, map);
    out.status = SqpStatus::kIterationLimit;
    return out;
  }

 private:
  // Slack part of ∇Jᵀd: Rs ‖max(g, 0)‖² has gradient 2 Rs max(g, 0) ∇g; ∇g δξ are the QP's rows.
  double slack_slope() const {
    const int n = ocp_->horizon();
    const double rs = ocp_->settings().slack_weight;
    double slope = 0.0;
    for (int i = 1; i < n; ++i) {
      const auto& st = problem_->stages[static_cast<std::size_t>(i)];
      slope += 2.0 * rs * st.c.cwiseMax(0.0).dot(st.E * solution_.x[static_cast<std::size_t>(i)]);
    }
    const auto& t = problem_->terminal;
    slope += 2.0 * rs * t.c.cwiseMax(0.0).dot(t.E * solution_.x.back());
    return slope;
  }

  // NLP first-order optimality at the returned point: the QP at δ = 0 has the NLP's KKT system, so
  // its multipliers at the last solve make the stationarity residual of the NLP; re-linearise at
  // the final point and evaluate it.
  void finish(SqpResult<Model>& out, const State& x, const Reference& v, const geometry::ObstacleMap& map) {
    const int n = ocp_->horizon();
    ocp_->linearize(out.trajectory, x, v, map, problem_.get());
    double r = 0.0;
    for (int i = 0; i < n; ++i) {
      const auto& st = problem_->stages[static_cast<std::size_t>(i)];
      const auto& y = solution_.y;
      // ∂L/∂ξ_i = q_i + Eᵀλ − y_i + A_iᵀ y_{i+1};  ∂L/∂μ_i = r_i + Lᵀλ + B_iᵀ y_{i+1} − λ_lb + λ_ub.
      Eigen::Matrix<double, NX, 1> gx = st.q - y[static_cast<std::size_t>(i)] + st.A.transpose() * y[static_cast<std::size_t>(i) + 1];
      if (st.E.rows() > 0) gx += st.E.transpose() * solution_.lam_soft[static_cast<std::size_t>(i)];
      Eigen::Matrix<double, NU, 1> gu = st.r + st.B.transpose() * y[static_cast<std::size_t>(i) + 1] -
                                        solution_.lam_lb[static_cast<std::size_t>(i)] + solution_.lam_ub[static_cast<std::size_t>(i)];
      if (i > 0) r = std::max(r, gx.template lpNorm<Eigen::Infinity>());  // ξ_0 is fixed by (7b)
      r = std::max(r, gu.template lpNorm<Eigen::Infinity>());
    }
    Eigen::Matrix<double, NX, 1> gn = problem_->terminal.q - solution_.y.back();
    if (problem_->terminal.E.rows() > 0) gn += problem_->terminal.E.transpose() * solution_.lam_soft.back();
    r = std::max(r, gn.template lpNorm<Eigen::Infinity>());
    out.kkt_residual = r;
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
};

}  // namespace fg::control::nmpc
