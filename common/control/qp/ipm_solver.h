#pragma once
// Structured interior-point solver of the QP (32) (see qp_problem.h):
// Mehrotra predictor-corrector on the homogeneous self-dual embedding of qp_residual.h, each Newton
// system solved by the Riccati recursion of riccati_solver.h (O(N (NX + NU)^3) per iteration).
//
//   IpmSolver<6, 2> solver(dims);               // all workspace allocated here
//   Problem<6, 2> qp(dims);  ... fill qp ...
//   Solution<6, 2> sol(dims);
//   solver.solve(qp, &sol);                      // cold start
//   solver.solve(qp, sol.x, sol.u, &sol);        // warm start from a primal guess
//
// Infeasibility: the embedding drives tau -> 0, kappa > 0 on infeasible problems. Once
// kappa > tau, the iterate's (y, lam) is tested as a Farkas certificate and its z as a ray of
// unboundedness (Residual::primal_infeasible / dual_infeasible, Settings::infeasibility_tolerance).
#include "common/control/qp/qp_bounds.h"
#include "common/control/qp/qp_problem.h"
#include "common/control/qp/qp_residual.h"
#include "common/control/qp/qp_types.h"
#include "common/control/qp/qp_validate.h"
#include "common/control/qp/qp_variable.h"
#include "common/control/qp/riccati_solver.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace fg::control::qp {

template <int NX, int NU>
class IpmSolver {
 public:
  explicit IpmSolver(const Dimensions& dims, const Settings& settings = Settings{});

  // Reallocates the workspace for other dimensions.
  void resize(const Dimensions& dims);
  const Dimensions& dimensions() const { return dims_; }
  Settings& settings() { return settings_; }
  const Settings& settings() const { return settings_; }

  // Cold start. out is resized if it does not fit the dimensions.
  Status solve(const Problem<NX, NU>& problem, Solution<NX, NU>* out);
  // Warm start from a primal guess x (N+1 states), u (N inputs): the guess is kept, margins are
  // taken from it and pushed to >= Settings::warm_start_margin, the multipliers of rows that the
  // guess makes active are estimated from the stationarity conditions, those of the others are
  // margin^2 / t; the costates follow from the state stationarity.
  Status solve(const Problem<NX, NU>& problem, const std::vector<Vec<NX>>& x, const std::vector<Vec<NU>>& u,
               Solution<NX, NU>* out);

 private:
  Status run(const Problem<NX, NU>& p, const std::vector<Vec<NX>>* x, const std::vector<Vec<NU>>* u,
             Solution<NX, NU>* out);
  bool cold_start(const Problem<NX, NU>& p);
  void warm_start(const Problem<NX, NU>& p, const std::vector<Vec<NX>>& x, const std::vector<Vec<NU>>& u);
  void balance_kappa();
  void build_tau_rhs(const Problem<NX, NU>& p);
  void build_rhs(double eta, double sigma_mu, const Variable<NX, NU>* affine);
  bool direction(const Problem<NX, NU>& p, const KktVector<NX, NU>& a, Variable<NX, NU>* d);
  bool refine(const Problem<NX, NU>& p, const KktVector<NX, NU>& a, Variable<NX, NU>* d);
  double phi(const Problem<NX, NU>& p, const Variable<NX, NU>& d) const;
  double tau_denominator(const Problem<NX, NU>& p) const;
  void extract(Status status, int iterations, Solution<NX, NU>* out) const;
  template <typename F>
  void for_each_pair(F f);

  Dimensions dims_;
  Settings settings_;
  FiniteBounds<NX, NU> bounds_;
  Variable<NX, NU> v_, dir_, affine_, sol1_, sol2_, correction_;
  Residual<NX, NU> res_, newton_res_;
  KktVector<NX, NU> rhs_, rhs_tau_, rhs_refine_;
  RiccatiSolver<NX, NU> linsys_;
  Eigen::VectorXd scratch_;  // one stage's rows (warm start)
  int pairs_ = 1;            // complementarity pairs, tau kappa included
  double denominator_ = -1.0;  // of the tau equation, < 0
};

// ---------------------------------------------------------------------------------------------
// Implementation.

template <int NX, int NU>
IpmSolver<NX, NU>::IpmSolver(const Dimensions& dims, const Settings& settings)
    : dims_(dims),
      settings_(settings),
      bounds_(std::max(dims.horizon(), 0)),
      v_(dims),
      dir_(dims),
      affine_(dims),
      sol1_(dims),
      sol2_(dims),
      correction_(dims),
      res_(dims),
      newton_res_(dims),
      rhs_(dims),
      rhs_tau_(dims),
      rhs_refine_(dims),
      linsys_(dims),
      scratch_(Eigen::VectorXd::Zero(std::max(
          dims.soft_rows.empty() ? 0 : *std::max_element(dims.soft_rows.begin(), dims.soft_rows.end()),
          dims.hard_rows.empty() ? 0 : *std::max_element(dims.hard_rows.begin(), dims.hard_rows.end())))) {}

template <int NX, int NU>
void IpmSolver<NX, NU>::resize(const Dimensions& dims) {
  *this = IpmSolver(dims, settings_);
}

template <int NX, int NU>
Status IpmSolver<NX, NU>::solve(const Problem<NX, NU>& problem, Solution<NX, NU>* out) {
  return run(problem, nullptr, nullptr, out);
}

template <int NX, int NU>
Status IpmSolver<NX, NU>::solve(const Problem<NX, NU>& problem, const std::vector<Vec<NX>>& x,
                                const std::vector<Vec<NU>>& u, Solution<NX, NU>* out) {
  return run(problem, &x, &u, out);
}

template <int NX, int NU>
Status IpmSolver<NX, NU>::run(const Problem<NX, NU>& p, const std::vector<Vec<NX>>* x,
                              const std::vector<Vec<NU>>* u, Solution<NX, NU>* out) {
  const auto fail = [out](Status status) {
    out->status = status;
    out->iterations = 0;
    return status;
  };
  Status status = validate(p, dims_);
  if (status != Status::kSolved) return fail(status);
  if (x != nullptr) {
    const auto n = static_cast<std::size_t>(dims_.horizon());
    if (x->size() != n + 1 || u->size() != n) return fail(Status::kInvalidInput);
    for (const auto& xi : *x) {
      if (!xi.allFinite()) return fail(Status::kNumericalFailure);
    }
    for (const auto& ui : *u) {
      if (!ui.allFinite()) return fail(Status::kNumericalFailure);
    }
  }
  if (!out->fits(dims_)) out->resize(dims_);

  bounds_.assign(p);
  pairs_ = 1 + bounds_.count;
  for (std::size_t i = 0; i < dims_.soft_rows.size(); ++i) pairs_ += 2 * dims_.soft_rows[i] + dims_.hard_rows[i];
  res_.prepare(p, bounds_);
  build_tau_rhs(p);
  linsys_.reset_regularizations();
  if (x != nullptr) {
    warm_start(p, *x, *u);
  } else if (!cold_start(p)) {
    extract(Status::kNumericalFailure, 0, out);
    return Status::kNumericalFailure;
  }

  const double eps = settings_.tolerance;
  int iter = 0;
  for (;; ++iter) {
    res_.evaluate(p, bounds_, v_);
    const auto& s = res_.sum;
    if (!std::isfinite(s.dual + s.eq + s.ineq + s.comp + res_.r.gap) || !(v_.tau > 0.0) || !std::isfinite(v_.kappa)) {
      status = Status::kNumericalFailure;
      break;
    }
    const Residuals rel = res_.relative(v_.tau);
#ifdef FG_QP_TRACE
    std::fprintf(stderr, "it %2d stat %.2e dyn %.2e ineq %.2e comp %.2e tau %.3e kappa %.3e gap %.2e\n", iter,
                 rel.stationarity, rel.dynamics, rel.inequality, rel.complementarity, v_.tau, v_.kappa, res_.r.gap);
#endif
    if (rel.stationarity <= eps && rel.dynamics <= eps && rel.inequality <= eps && rel.complementarity <= eps) {
      status = Status::kSolved;
      break;
    }
    // Infeasibility tests once the embedding has turned towards tau -> 0 (kappa > tau).
    if (v_.kappa > v_.tau) {
      if (res_.primal_infeasible(settings_.infeasibility_tolerance)) {
        status = Status::kPrimalInfeasible;
        break;
      }
      if (res_.dual_infeasible(settings_.infeasibility_tolerance)) {
        status = Status::kDualInfeasible;
        break;
      }
    }
    if (iter >= settings_.max_iterations) {
      status = Status::kMaxIterations;
      break;
    }
    if (!linsys_.factor(p, v_, settings_.regularization)) {
      status = Status::kNumericalFailure;
      break;
    }
    // The tau-direction of the Newton system: K sol2 = (-q, -f, -b, 0), same for both steps.
    linsys_.solve(p, bounds_, v_, rhs_tau_, &sol2_);
    denominator_ = tau_denominator(p);
    const double mu = v_.complementarity() / pairs_;
    // Predictor (affine scaling): eta = 1, sigma = 0.
    build_rhs(1.0, 0.0, nullptr);
    if (!direction(p, rhs_, &affine_) || !refine(p, rhs_, &affine_)) {
      status = Status::kNumericalFailure;
      break;
    }
    const double alpha_aff = std::min(1.0, v_.max_step(affine_));
    const double mu_aff = v_.complementarity(alpha_aff, affine_) / pairs_;
    // Mehrotra centering sigma = (mu_aff / mu)^3; corrector with eta = 1 - sigma and the
    // second-order term dt_aff .* dlam_aff.
    double sigma = std::clamp(std::pow(mu_aff / mu, 3), 0.0, 1.0);
    // Once only complementarity is left, aim at 0.1 x its tolerance instead of overshooting:
    // lam/t of active rows, and the cancellation it brings, grows like 1/mu.
    if (rel.stationarity <= eps && rel.dynamics <= eps && rel.inequality <= eps) {
      const double mu_floor = 0.1 * eps * std::max(1.0, std::abs(res_.objective(v_.tau))) * v_.tau * v_.tau;
      sigma = std::max(sigma, std::min(1.0, mu_floor / mu));
    }
    build_rhs(1.0 - sigma, sigma * mu, &affine_);
    if (!direction(p, rhs_, &dir_) || !refine(p, rhs_, &dir_)) {
      status = Status::kNumericalFailure;
      break;
    }
    // Fraction to the boundary.
    const double alpha = std::min(1.0, settings_.step_fraction * v_.max_step(dir_));
    v_.axpy(alpha, dir_);
#ifdef FG_QP_TRACE
    std::fprintf(stderr, "   alpha_aff %.3e sigma %.3e alpha %.3e mu %.3e denom %.3e dtau %.3e\n", alpha_aff, sigma,
                 alpha, mu, denominator_, dir_.tau);
#endif
  }
  extract(status, iter, out);
  return status;
}

// Visits every active (margin, multiplier) pair: soft rows, slacks, hard rows, finite bounds.
template <int NX, int NU>
template <typename F>
void IpmSolver<NX, NU>::for_each_pair(F f) {
  for (std::size_t i = 0; i < v_.stages.size(); ++i) {
    auto& vi = v_.stages[i];
    for (Eigen::Index j = 0; j < vi.s.size(); ++j) {
      f(vi.t_soft(j), vi.lam_soft(j));
      f(vi.s(j), vi.lam_slack(j));
    }
    for (Eigen::Index j = 0; j < vi.t_hard.size(); ++j) f(vi.t_hard(j), vi.lam_hard(j));
    const auto& b = bounds_.stages[i];
    for (int j = 0; j < NU; ++j) {
      if (b.has_lb(j) > 0.0) f(vi.t_lb(j), vi.lam_lb(j));
      if (b.has_ub(j) > 0.0) f(vi.t_ub(j), vi.lam_ub(j));
    }
  }
}

// Cold start: the Newton system at t = lam = s = lam_slack = 1 with right-hand side
// (-q, -f, -b, 0) gives z = argmin 1/2 z'Pz + q'z + 1/2 ||C z + b||^2 s.t. F z + f = 0 and
// t = -(C z + b) = -lam; both are then shifted into the interior (Mehrotra's LP heuristic).
template <int NX, int NU>
bool IpmSolver<NX, NU>::cold_start(const Problem<NX, NU>& p) {
  for (std::size_t i = 0; i < v_.stages.size(); ++i) {
    auto& vi = v_.stages[i];
    vi.x.setZero();
    vi.u.setZero();
    vi.y.setZero();
    vi.s.setOnes();
    vi.lam_slack.setOnes();
    vi.t_soft.setOnes();
    vi.lam_soft.setOnes();
    vi.t_hard.setOnes();
    vi.lam_hard.setOnes();
    vi.t_lb.setOnes();
    vi.t_ub.setOnes();
    vi.lam_lb = bounds_.stages[i].has_lb;
    vi.lam_ub = bounds_.stages[i].has_ub;
  }
  v_.tau = 1.0;
  v_.kappa = 1.0;
  if (!linsys_.factor(p, v_, settings_.regularization)) return false;
  linsys_.solve(p, bounds_, v_, rhs_tau_, &sol2_);
  for (std::size_t i = 0; i < v_.stages.size(); ++i) {
    auto& vi = v_.stages[i];
    const auto& di = sol2_.stages[i];
    const auto& b = bounds_.stages[i];
    vi.x = di.x;
    vi.u = di.u;
    vi.y = di.y;
    vi.s = di.s;
    vi.lam_slack = di.lam_slack;
    vi.t_soft = di.t_soft;
    vi.lam_soft = di.lam_soft;
    vi.t_hard = di.t_hard;
    vi.lam_hard = di.lam_hard;
    // Dormant pairs of infinite bounds stay (1, 0).
    vi.t_lb = (b.has_lb.array() > 0.0).select(di.t_lb, 1.0);
    vi.t_ub = (b.has_ub.array() > 0.0).select(di.t_ub, 1.0);
    vi.lam_lb = b.has_lb.cwiseProduct(di.lam_lb);
    vi.lam_ub = b.has_ub.cwiseProduct(di.lam_ub);
  }
  // Per pair: t = max(t, theta), lam = theta^2 / t (theta = 1).
  for_each_pair([](double& t, double& l) {
    t = std::max(t, 1.0); l = 0.1 / t;
  });
  balance_kappa();
  return true;
}

template <int NX, int NU>
void IpmSolver<NX, NU>::warm_start(const Problem<NX, NU>& p, const std::vector<Vec<NX>>& x,
                                   const std::vector<Vec<NU>>& u) {
  const double delta = settings_.warm_start_margin;
  const int n = p.horizon();
  // Margins from the guess, pushed to >= delta; inactive rows get lam = delta^2 / t.
  const auto inactive = [delta](double t) { return delta * delta / t; };
  // Soft rows: s = max(row, 0) + delta; the slack stationarity rs s + sigma = lam_soft + lam_slack
  // gives the multiplier of whichever of the two is active.
  const auto soft = [&](const Eigen::Ref<const Eigen::VectorXd>& row, const Eigen::VectorXd& rs, const Eigen::VectorXd& sigma,
                        StageVariable<NX, NU>& vi) {
    for (Eigen::Index j = 0; j < row.size(); ++j) {
      vi.s(j) = std::max(row(j), 0.0) + delta;
      vi.t_soft(j) = vi.s(j) - row(j);
      const double g = std::max(rs(j) * vi.s(j) + sigma(j), delta);
      const bool active = row(j) > 0.0;
      vi.lam_soft(j) = active ? g : inactive(vi.t_soft(j));
      vi.lam_slack(j) = active ? inactive(vi.s(j)) : g;
    }
  };
  const auto hard = [&](const Eigen::Ref<const Eigen::VectorXd>& row, StageVariable<NX, NU>& vi) {
    for (Eigen::Index j = 0; j < row.size(); ++j) {
      vi.t_hard(j) = std::max(-row(j), delta);
      vi.lam_hard(j) = inactive(vi.t_hard(j));
    }
  };
  for (int i = 0; i <= n; ++i) {
    auto& vi = v_.stages[static_cast<std::size_t>(i)];
    vi.x = x[static_cast<std::size_t>(i)];
    if (i < n) {
      const auto& st = p.stages[static_cast<std::size_t>(i)];
      vi.u = u[static_cast<std::size_t>(i)];
      auto soft_row = scratch_.head(st.c.size());
      soft_row.noalias() = st.E * vi.x;
      soft_row.noalias() += st.L * vi.u;
      soft_row += st.c;
      soft(soft_row, st.rs, st.sigma, vi);
      auto hard_row = scratch_.head(st.h.size());
      hard_row.noalias() = st.G * vi.x;
      hard_row.noalias() += st.H * vi.u;
      hard_row += st.h;
      hard(hard_row, vi);
    } else {
      const auto& tn = p.terminal;
      auto soft_row = scratch_.head(tn.c.size());
      soft_row.noalias() = tn.E * vi.x;
      soft_row += tn.c;
      soft(soft_row, tn.rs, tn.sigma, vi);
      auto hard_row = scratch_.head(tn.h.size());
      hard_row.noalias() = tn.G * vi.x;
      hard_row += tn.h;
      hard(hard_row, vi);
    }
  }
  // Costates from the state stationarity (backward), bound multipliers of active bounds from the
  // input stationarity: lam_lb - lam_ub = S x + R u + r + B'y_{i+1} + L'lam_soft + H'lam_hard.
  {
    auto& vn = v_.stages[static_cast<std::size_t>(n)];
    const auto& tn = p.terminal;
    vn.y = tn.Q * vn.x + tn.q;
    if (tn.c.size() > 0) vn.y.noalias() += tn.E.transpose() * vn.lam_soft;
    if (tn.h.size() > 0) vn.y.noalias() += tn.G.transpose() * vn.lam_hard;
  }
  for (int i = n - 1; i >= 0; --i) {
    const auto& st = p.stages[static_cast<std::size_t>(i)];
    const auto& b = bounds_.stages[static_cast<std::size_t>(i)];
    auto& vi = v_.stages[static_cast<std::size_t>(i)];
    const auto& yn = v_.stages[static_cast<std::size_t>(i) + 1].y;
    Vec<NU> gu = st.S * vi.x + st.R * vi.u + st.r + st.B.transpose() * yn;
    vi.y = st.Q * vi.x + st.S.transpose() * vi.u + st.q + st.A.transpose() * yn;
    if (st.c.size() > 0) {
      gu.noalias() += st.L.transpose() * vi.lam_soft;
      vi.y.noalias() += st.E.transpose() * vi.lam_soft;
    }
    if (st.h.size() > 0) {
      gu.noalias() += st.H.transpose() * vi.lam_hard;
      vi.y.noalias() += st.G.transpose() * vi.lam_hard;
    }
    for (int j = 0; j < NU; ++j) {
      vi.t_lb(j) = 1.0;
      vi.lam_lb(j) = 0.0;
      vi.t_ub(j) = 1.0;
      vi.lam_ub(j) = 0.0;
      if (b.has_lb(j) > 0.0) {
        const double t = vi.u(j) - b.lb(j);
        vi.t_lb(j) = std::max(t, delta);
        vi.lam_lb(j) = t < delta ? std::max(gu(j), delta) : inactive(vi.t_lb(j));
      }
      if (b.has_ub(j) > 0.0) {
        const double t = b.ub(j) - vi.u(j);
        vi.t_ub(j) = std::max(t, delta);
        vi.lam_ub(j) = t < delta ? std::max(-gu(j), delta) : inactive(vi.t_ub(j));
      }
    }
  }
  v_.tau = 1.0;
  balance_kappa();
}

// kappa = mean complementarity of the other pairs (tau = 1), so that tau kappa starts centred.
template <int NX, int NU>
void IpmSolver<NX, NU>::balance_kappa() {
  v_.kappa = 0.0;
  const double others = v_.complementarity();
  v_.kappa = pairs_ > 1 ? others / (pairs_ - 1) / v_.tau : 1.0;
  if (!(v_.kappa > 0.0)) v_.kappa = 1.0;
}

// (-q, -f, -b, 0): the coefficients of dtau in the Newton system.
template <int NX, int NU>
void IpmSolver<NX, NU>::build_tau_rhs(const Problem<NX, NU>& p) {
  const int n = p.horizon();
  rhs_tau_.stages[0].eq = -p.x0;
  for (int i = 0; i < n; ++i) {
    const auto& st = p.stages[static_cast<std::size_t>(i)];
    const auto& b = bounds_.stages[static_cast<std::size_t>(i)];
    auto& a = rhs_tau_.stages[static_cast<std::size_t>(i)];
    a.dual_x = -st.q;
    a.dual_u = -st.r;
    a.dual_s = -st.sigma;
    rhs_tau_.stages[static_cast<std::size_t>(i) + 1].eq = -st.d;
    a.ineq_soft = -st.c;
    a.ineq_hard = -st.h;
    a.ineq_lb = -b.lb;
    a.ineq_ub = b.ub;
  }
  auto& a = rhs_tau_.stages[static_cast<std::size_t>(n)];
  a.dual_x = -p.terminal.q;
  a.dual_s = -p.terminal.sigma;
  a.ineq_soft = -p.terminal.c;
  a.ineq_hard = -p.terminal.h;
  for (auto& st : rhs_tau_.stages) {
    st.comp_soft.setZero();
    st.comp_slack.setZero();
    st.comp_hard.setZero();
    st.comp_lb.setZero();
    st.comp_ub.setZero();
  }
}

// Right-hand side of the Newton step: -eta r for the linear rows, and
// -(t .* lam + dt_aff .* dlam_aff - sigma mu) for the complementarity rows (Mehrotra corrector;
// affine == nullptr: predictor).
template <int NX, int NU>
void IpmSolver<NX, NU>::build_rhs(double eta, double sigma_mu, const Variable<NX, NU>* affine) {
  for (std::size_t i = 0; i < rhs_.stages.size(); ++i) {
    const auto& r = res_.r.stages[i];
    const auto& b = bounds_.stages[i];
    auto& a = rhs_.stages[i];
    a.dual_x = -eta * r.dual_x;
    a.dual_u = -eta * r.dual_u;
    a.dual_s = -eta * r.dual_s;
    a.eq = -eta * r.eq;
    a.ineq_soft = -eta * r.ineq_soft;
    a.ineq_hard = -eta * r.ineq_hard;
    a.ineq_lb = -eta * r.ineq_lb;
    a.ineq_ub = -eta * r.ineq_ub;
    a.comp_soft.array() = sigma_mu - r.comp_soft.array();
    a.comp_slack.array() = sigma_mu - r.comp_slack.array();
    a.comp_hard.array() = sigma_mu - r.comp_hard.array();
    a.comp_lb = sigma_mu * b.has_lb - r.comp_lb;
    a.comp_ub = sigma_mu * b.has_ub - r.comp_ub;
    if (affine != nullptr) {
      const auto& d = affine->stages[i];
      a.comp_soft -= d.t_soft.cwiseProduct(d.lam_soft);
      a.comp_slack -= d.s.cwiseProduct(d.lam_slack);
      a.comp_hard -= d.t_hard.cwiseProduct(d.lam_hard);
      a.comp_lb -= d.t_lb.cwiseProduct(d.lam_lb);
      a.comp_ub -= d.t_ub.cwiseProduct(d.lam_ub);
    }
  }
  rhs_.gap = -eta * res_.r.gap;
  rhs_.comp_tau = sigma_mu - res_.r.comp_tau - (affine != nullptr ? affine->tau * affine->kappa : 0.0);
}

// Newton direction for the right-hand side a: d = sol1 + dtau sol2 with K sol1 = a and dtau from
// the tau row
//   (2Pz/tau + q)'dz - (z'Pz/tau^2) dtau - f'dy - b'dlam + dkappa = a_gap,
//   kappa dtau + tau dkappa = a_comp_tau.
template <int NX, int NU>
bool IpmSolver<NX, NU>::direction(const Problem<NX, NU>& p, const KktVector<NX, NU>& a, Variable<NX, NU>* d) {
  linsys_.solve(p, bounds_, v_, a, &sol1_);
  const double dtau = (a.gap - a.comp_tau / v_.tau - phi(p, sol1_)) / denominator_;
  if (!std::isfinite(dtau)) return false;
  d->assign_sum(sol1_, dtau, sol2_);
  d->tau = dtau;
  d->kappa = (a.comp_tau - v_.kappa * dtau) / v_.tau;
  return true;
}

// One step of iterative refinement on the unreduced Newton system: d += K^-1 (a - K d). Near the
// solution lam/t is huge for active rows and the multipliers' directions lose digits to
// cancellation (dlam = D (C dz + ...)); the residual of that error is small, so one correction
// restores the accuracy.
template <int NX, int NU>
bool IpmSolver<NX, NU>::refine(const Problem<NX, NU>& p, const KktVector<NX, NU>& a, Variable<NX, NU>* d) {
  newton_res_.apply(p, bounds_, *d);
  for (std::size_t i = 0; i < rhs_refine_.stages.size(); ++i) {
    const auto& k = newton_res_.r.stages[i];
    const auto& ai = a.stages[i];
    const auto& vi = v_.stages[i];
    const auto& di = d->stages[i];
    auto& e = rhs_refine_.stages[i];
    e.dual_x = ai.dual_x - k.dual_x;
    e.dual_u = ai.dual_u - k.dual_u;
    e.dual_s = ai.dual_s - k.dual_s;
    e.eq = ai.eq - k.eq;
    e.ineq_soft = ai.ineq_soft - k.ineq_soft;
    e.ineq_hard = ai.ineq_hard - k.ineq_hard;
    e.ineq_lb = ai.ineq_lb - k.ineq_lb;
    e.ineq_ub = ai.ineq_ub - k.ineq_ub;
    // comp rows of the Newton matrix: lam .* dt + t .* dlam.
    e.comp_soft = ai.comp_soft - vi.lam_soft.cwiseProduct(di.t_soft) - vi.t_soft.cwiseProduct(di.lam_soft);
    e.comp_slack = ai.comp_slack - vi.lam_slack.cwiseProduct(di.s) - vi.s.cwiseProduct(di.lam_slack);
    e.comp_hard = ai.comp_hard - vi.lam_hard.cwiseProduct(di.t_hard) - vi.t_hard.cwiseProduct(di.lam_hard);
    e.comp_lb = ai.comp_lb - vi.lam_lb.cwiseProduct(di.t_lb) - vi.t_lb.cwiseProduct(di.lam_lb);
    e.comp_ub = ai.comp_ub - vi.lam_ub.cwiseProduct(di.t_ub) - vi.t_ub.cwiseProduct(di.lam_ub);
  }
  rhs_refine_.gap = a.gap - (phi(p, *d) - res_.sum.zPz / (v_.tau * v_.tau) * d->tau + d->kappa);
  rhs_refine_.comp_tau = a.comp_tau - (v_.kappa * d->tau + v_.tau * d->kappa);
  if (!direction(p, rhs_refine_, &correction_)) return false;
  d->axpy(1.0, correction_);
#ifdef FG_QP_TRACE
  {
    double before = 0, after = 0;
    for (auto& e : rhs_refine_.stages) before = std::max({before, e.dual_x.cwiseAbs().maxCoeff(), e.dual_u.cwiseAbs().maxCoeff()});
    newton_res_.apply(p, bounds_, *d);
    for (std::size_t i = 0; i < rhs_refine_.stages.size(); ++i) after = std::max({after, (a.stages[i].dual_x - newton_res_.r.stages[i].dual_x).cwiseAbs().maxCoeff(), (a.stages[i].dual_u - newton_res_.r.stages[i].dual_u).cwiseAbs().maxCoeff()});
    std::fprintf(stderr, "   refine dual residual %.2e -> %.2e\n", before, after);
  }
#endif
  return true;
}

// phi(d) = (2Pz/tau + q)'dz - f'dy - b'dlam at the current iterate.
template <int NX, int NU>
double IpmSolver<NX, NU>::phi(const Problem<NX, NU>& p, const Variable<NX, NU>& d) const {
  const double two_tau = 2.0 / v_.tau;
  const int n = p.horizon();
  double sum = -p.x0.dot(d.stages[0].y);
  for (int i = 0; i < n; ++i) {
    const auto& st = p.stages[static_cast<std::size_t>(i)];
    const auto& b = bounds_.stages[static_cast<std::size_t>(i)];
    const auto& di = d.stages[static_cast<std::size_t>(i)];
    sum += (two_tau * res_.Pz_x[static_cast<std::size_t>(i)] + st.q).dot(di.x) +
           (two_tau * res_.Pz_u[static_cast<std::size_t>(i)] + st.r).dot(di.u) +
           (two_tau * res_.Pz_s[static_cast<std::size_t>(i)] + st.sigma).dot(di.s) -
           st.d.dot(d.stages[static_cast<std::size_t>(i) + 1].y) - st.c.dot(di.lam_soft) - st.h.dot(di.lam_hard) -
           b.lb.dot(di.lam_lb) + b.ub.dot(di.lam_ub);
  }
  const auto& tn = p.terminal;
  const auto& dn = d.stages[static_cast<std::size_t>(n)];
  sum += (two_tau * res_.Pz_x[static_cast<std::size_t>(n)] + tn.q).dot(dn.x) +
         (two_tau * res_.Pz_s[static_cast<std::size_t>(n)] + tn.sigma).dot(dn.s) - tn.c.dot(dn.lam_soft) -
         tn.h.dot(dn.lam_hard);
  return sum;
}

// Denominator of dtau: phi(sol2) - z'Pz/tau^2 - kappa/tau, evaluated in the equivalent form
// -(||dz2 - z/tau||_P^2 + sum lam/t dt2^2 + kappa/tau) that the Newton system implies (< 0).
template <int NX, int NU>
double IpmSolver<NX, NU>::tau_denominator(const Problem<NX, NU>& p) const {
  const double inv_tau = 1.0 / v_.tau;
  const int n = p.horizon();
  const auto diag = [](const Eigen::VectorXd& l, const Eigen::VectorXd& t, const Eigen::VectorXd& dt) {
    return (l.array() * dt.array().square() / t.array()).sum();
  };
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const auto& vi = v_.stages[static_cast<std::size_t>(i)];
    const auto& di = sol2_.stages[static_cast<std::size_t>(i)];
    const Vec<NX> ex = di.x - inv_tau * vi.x;
    const Eigen::VectorXd& rs = i < n ? p.stages[static_cast<std::size_t>(i)].rs : p.terminal.rs;
    sum += (rs.array() * (di.s - inv_tau * vi.s).array().square()).sum();
    sum += diag(vi.lam_soft, vi.t_soft, di.t_soft) + diag(vi.lam_slack, vi.s, di.s) +
           diag(vi.lam_hard, vi.t_hard, di.t_hard);
    if (i < n) {
      const auto& st = p.stages[static_cast<std::size_t>(i)];
      const Vec<NU> eu = di.u - inv_tau * vi.u;
      sum += ex.dot(st.Q * ex) + 2.0 * eu.dot(st.S * ex) + eu.dot(st.R * eu);
      sum += (vi.lam_lb.array() * di.t_lb.array().square() / vi.t_lb.array()).sum() +
             (vi.lam_ub.array() * di.t_ub.array().square() / vi.t_ub.array()).sum();
    } else {
      sum += ex.dot(p.terminal.Q * ex);
    }
  }
  return -(sum + v_.kappa * inv_tau);
}

template <int NX, int NU>
void IpmSolver<NX, NU>::extract(Status status, int iterations, Solution<NX, NU>* out) const {
  out->status = status;
  out->iterations = iterations;
  out->regularizations = linsys_.regularizations();
  const double tau = v_.tau;
  out->residuals = res_.relative(tau);
  out->absolute_residuals = res_.absolute(tau);
  out->objective = res_.objective(tau);
  // Scalings: the QP point is v / tau; a Farkas certificate is normalised to f'y + b'lam = 1, a
  // ray of unboundedness to q'z = -1.
  double primal = 1.0 / tau;
  double dual = 1.0 / tau;
  if (status == Status::kPrimalInfeasible) dual = 1.0 / (res_.sum.fy + res_.sum.blam);
  if (status == Status::kDualInfeasible) primal = -1.0 / res_.sum.qz;
  const int n = dims_.horizon();
  for (int i = 0; i <= n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const auto& vi = v_.stages[k];
    out->x[k] = primal * vi.x;
    out->y[k] = dual * vi.y;
    out->s[k] = primal * vi.s;
    out->lam_soft[k] = dual * vi.lam_soft;
    out->lam_slack[k] = dual * vi.lam_slack;
    out->lam_hard[k] = dual * vi.lam_hard;
    if (i < n) {
      out->u[k] = primal * vi.u;
      out->lam_lb[k] = dual * vi.lam_lb;
      out->lam_ub[k] = dual * vi.lam_ub;
    }
  }
}

}  // namespace fg::control::qp

namespace fg::control::qp {
// Instantiated once in qp.cc: the NMPC's size and the generic test sizes.
extern template class IpmSolver<6, 2>;
extern template class IpmSolver<4, 2>;
extern template class IpmSolver<3, 1>;
}  // namespace fg::control::qp
