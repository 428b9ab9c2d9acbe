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
#include "common/control/qp/qp_masks.h"
#include "common/control/qp/qp_problem.h"
#include "common/control/qp/qp_residual.h"
#include "common/control/qp/qp_types.h"
#include "common/control/qp/qp_validate.h"
#include "common/control/qp/qp_variable.h"
#include "common/control/qp/riccati_solver.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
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
  void build_data_rhs(const Problem<NX, NU>& p);
  void build_rhs(double eta, double sigma_mu, const Variable<NX, NU>* affine);
  bool direction(const Problem<NX, NU>& p, const KktVector<NX, NU>& a, Variable<NX, NU>* d);
  double phi(const Problem<NX, NU>& p, const Variable<NX, NU>& d) const;
  void tau_direction(const Problem<NX, NU>& p);
  void extract(Status status, int iterations, Solution<NX, NU>* out) const;
  template <typename F>
  void for_each_pair(F f);

  Dimensions dims_;
  Settings settings_;
  Masks<NX, NU> masks_;
  Variable<NX, NU> v_, dir_, affine_, sol1_, sol2_, ray_offset_;
  Residual<NX, NU> res_;
  KktVector<NX, NU> rhs_, rhs_data_, rhs_ray_;
  RiccatiSolver<NX, NU> linsys_;
  Eigen::VectorXd scratch_;    // one stage's rows (warm start)
  int pairs_ = 1;              // complementarity pairs, tau kappa included
  double denominator_ = -1.0;  // of the tau equation, < 0
};

// ---------------------------------------------------------------------------------------------
// Implementation.

template <int NX, int NU>
IpmSolver<NX, NU>::IpmSolver(const Dimensions& dims, const Settings& settings)
    : dims_(dims),
      settings_(settings),
      masks_(dims),
      v_(dims),
      dir_(dims),
      affine_(dims),
      sol1_(dims),
      sol2_(dims),
      ray_offset_(dims),
      res_(dims),
      rhs_(dims),
      rhs_data_(dims),
      rhs_ray_(dims),
      linsys_(dims),
      scratch_(Eigen::VectorXd::Zero(
          std::max(dims.soft_rows.empty() ? 0 : *std::max_element(dims.soft_rows.begin(), dims.soft_rows.end()),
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
Status IpmSolver<NX, NU>::run(const Problem<NX, NU>& p, const std::vector<Vec<NX>>* x, const std::vector<Vec<NU>>* u,
                              Solution<NX, NU>* out) {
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

  masks_.assign(p);
  pairs_ = 1 + masks_.pairs;
  for (std::size_t i = 0; i < dims_.soft_rows.size(); ++i) pairs_ += dims_.soft_rows[i] + dims_.hard_rows[i];
  res_.prepare(p, masks_);
  build_data_rhs(p);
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
    res_.evaluate(p, masks_, v_);
    const auto& s = res_.sum;
    if (!std::isfinite(s.dual + s.eq + s.ineq + s.comp + res_.r.gap) || !(v_.tau > 0.0) || !std::isfinite(v_.kappa)) {
      status = Status::kNumericalFailure;
      break;
    }
    const Residuals rel = res_.relative(v_.tau);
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
    if (!linsys_.factor(p, masks_, v_, settings_.regularization)) {
      status = Status::kNumericalFailure;
      break;
    }
    tau_direction(p);
    const double mu = v_.complementarity() / pairs_;
    // Predictor (affine scaling): eta = 1, sigma = 0.
    build_rhs(1.0, 0.0, nullptr);
    if (!direction(p, rhs_, &affine_)) {
      status = Status::kNumericalFailure;
      break;
    }
    const double alpha_aff = std::min(1.0, v_.max_step(affine_, masks_));
    const double mu_aff = v_.complementarity(alpha_aff, affine_) / pairs_;
    // Mehrotra centering sigma = (mu_aff / mu)^3; corrector with eta = 1 - sigma and the
    // second-order term dt_aff .* dlam_aff.
    const double sigma = std::clamp(std::pow(mu_aff / mu, 3), 0.0, 1.0);
    build_rhs(1.0 - sigma, sigma * mu, &affine_);
    if (!direction(p, rhs_, &dir_)) {
      status = Status::kNumericalFailure;
      break;
    }
    // Fraction to the boundary.
    const double alpha = std::min(1.0, settings_.step_fraction * v_.max_step(dir_, masks_));
    v_.axpy(alpha, dir_);
  }
  extract(status, iter, out);
  return status;
}

// Visits every (margin, multiplier) pair that exists: soft rows, slacks with s >= 0, hard rows,
// finite bounds.
template <int NX, int NU>
template <typename F>
void IpmSolver<NX, NU>::for_each_pair(F f) {
  for (std::size_t i = 0; i < v_.stages.size(); ++i) {
    auto& vi = v_.stages[i];
    const auto& b = masks_.stages[i];
    for (Eigen::Index j = 0; j < vi.s.size(); ++j) {
      f(vi.t_soft(j), vi.lam_soft(j));
      if (b.slack_bound(j) > 0.0) f(vi.s(j), vi.lam_slack(j));
    }
    for (Eigen::Index j = 0; j < vi.t_hard.size(); ++j) f(vi.t_hard(j), vi.lam_hard(j));
    for (int j = 0; j < NU; ++j) {
      if (b.has_lb(j) > 0.0) f(vi.t_lb(j), vi.lam_lb(j));
      if (b.has_ub(j) > 0.0) f(vi.t_ub(j), vi.lam_ub(j));
    }
  }
}

// Cold start: the Newton system at t = lam = s = lam_slack = 1 with right-hand side
// (-q, -f, -b, 0) gives z = argmin 1/2 z'Pz + q'z + 1/2 ||C z + b||^2 s.t. F z + f = 0 (so the
// dynamics hold from the start) and its margins t = -(C z + b).
template <int NX, int NU>
bool IpmSolver<NX, NU>::cold_start(const Problem<NX, NU>& p) {
  for (std::size_t i = 0; i < v_.stages.size(); ++i) {
    auto& vi = v_.stages[i];
    vi.x.setZero();
    vi.u.setZero();
    vi.y.setZero();
    vi.s.setOnes();
    vi.lam_slack = masks_.stages[i].slack_bound;
    vi.t_soft.setOnes();
    vi.lam_soft.setOnes();
    vi.t_hard.setOnes();
    vi.lam_hard.setOnes();
    vi.t_lb.setOnes();
    vi.t_ub.setOnes();
    vi.lam_lb = masks_.stages[i].has_lb;
    vi.lam_ub = masks_.stages[i].has_ub;
  }
  v_.tau = 1.0;
  v_.kappa = 1.0;
  if (!linsys_.factor(p, masks_, v_, settings_.regularization)) return false;
  linsys_.solve(p, masks_, v_, rhs_data_, &sol2_);
  for (std::size_t i = 0; i < v_.stages.size(); ++i) {
    auto& vi = v_.stages[i];
    const auto& di = sol2_.stages[i];
    const auto& b = masks_.stages[i];
    vi.x = di.x;
    vi.u = di.u;
    vi.y = di.y;
    vi.s = di.s;
    vi.t_soft = di.t_soft;
    vi.t_hard = di.t_hard;
    // Dormant pairs of infinite bounds stay (1, 0); the multipliers are set below.
    vi.t_lb = (b.has_lb.array() > 0.0).select(di.t_lb, 1.0);
    vi.t_ub = (b.has_ub.array() > 0.0).select(di.t_ub, 1.0);
    vi.lam_lb.setZero();
    vi.lam_ub.setZero();
  }
  // Into the interior pair by pair: t = max(t, 1), lam = 1 / t (rows that z violates start at
  // t = lam = 1, the others with their margin and a small multiplier).
  for_each_pair([](double& t, double& l) {
    t = std::max(t, 1.0);
    l = 1.0 / t;
  });
  balance_kappa();
  return true;
}

template <int NX, int NU>
void IpmSolver<NX, NU>::warm_start(const Problem<NX, NU>& p, const std::vector<Vec<NX>>& x,
                                   const std::vector<Vec<NU>>& u) {
  const double delta = settings_.warm_start_margin;
  const double mu = delta * delta;
  const int n = p.horizon();
  // Every pair starts with t lam = mu (centred): a pair whose guessed margin t_guess is >= delta
  // keeps it, with lam = mu / t; the others get lam = max(estimate, delta), t = max(t_guess,
  // mu / lam). The primal guess itself is kept, so the only residual this leaves is t - t_guess.
  const auto pair = [delta, mu](double t_guess, double lam_estimate, double& t, double& lam) {
    if (t_guess >= delta) {
      t = t_guess;
      lam = mu / t;
    } else {
      lam = std::max(lam_estimate, delta);
      t = std::max(t_guess, mu / lam);
    }
  };
  // Soft rows: s = max(row, 0) and the slack stationarity rs s + sigma = lam_soft + lam_slack
  // gives the estimate of whichever of the two pairs is active.
  const auto soft = [&](const Eigen::Ref<const Eigen::VectorXd>& row, const Eigen::VectorXd& rs,
                        const Eigen::VectorXd& sigma, const Eigen::VectorXd& slack_bound, StageVariable<NX, NU>& vi) {
    for (Eigen::Index j = 0; j < row.size(); ++j) {
      const bool violated = row(j) > 0.0;
      const double g = rs(j) * std::max(row(j), 0.0) + sigma(j);
      vi.s(j) = std::max(row(j), 0.0);
      vi.lam_slack(j) = 0.0;
      if (slack_bound(j) > 0.0) pair(vi.s(j), violated ? 0.0 : g, vi.s(j), vi.lam_slack(j));
      pair(vi.s(j) - row(j), violated ? g : 0.0, vi.t_soft(j), vi.lam_soft(j));
    }
  };
  const auto hard = [&](const Eigen::Ref<const Eigen::VectorXd>& row, StageVariable<NX, NU>& vi) {
    for (Eigen::Index j = 0; j < row.size(); ++j) pair(-row(j), 0.0, vi.t_hard(j), vi.lam_hard(j));
  };
  for (int i = 0; i <= n; ++i) {
    auto& vi = v_.stages[static_cast<std::size_t>(i)];
    vi.x = i == 0 ? Vec<NX>(p.x0)
                  : Vec<NX>(p.stages[static_cast<std::size_t>(i) - 1].A * v_.stages[static_cast<std::size_t>(i) - 1].x +
                            p.stages[static_cast<std::size_t>(i) - 1].B * v_.stages[static_cast<std::size_t>(i) - 1].u +
                            p.stages[static_cast<std::size_t>(i) - 1].d);
    (void)x;
    if (i < n) {
      const auto& st = p.stages[static_cast<std::size_t>(i)];
      vi.u = u[static_cast<std::size_t>(i)];
      auto soft_row = scratch_.head(st.c.size());
      soft_row.noalias() = st.E * vi.x;
      soft_row.noalias() += st.L * vi.u;
      soft_row += st.c;
      soft(soft_row, st.rs, st.sigma, masks_.stages[static_cast<std::size_t>(i)].slack_bound, vi);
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
      soft(soft_row, tn.rs, tn.sigma, masks_.stages[static_cast<std::size_t>(i)].slack_bound, vi);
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
    const auto& b = masks_.stages[static_cast<std::size_t>(i)];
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
      if (b.has_lb(j) > 0.0) pair(vi.u(j) - b.lb(j), gu(j), vi.t_lb(j), vi.lam_lb(j));
      if (b.has_ub(j) > 0.0) pair(b.ub(j) - vi.u(j), -gu(j), vi.t_ub(j), vi.lam_ub(j));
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

// (-q, -f, -b, 0): the coefficients of dtau in the Newton system (the cold start solves with it).
template <int NX, int NU>
void IpmSolver<NX, NU>::build_data_rhs(const Problem<NX, NU>& p) {
  const int n = p.horizon();
  rhs_data_.stages[0].eq = -p.x0;
  for (int i = 0; i < n; ++i) {
    const auto& st = p.stages[static_cast<std::size_t>(i)];
    const auto& b = masks_.stages[static_cast<std::size_t>(i)];
    auto& a = rhs_data_.stages[static_cast<std::size_t>(i)];
    a.dual_x = -st.q;
    a.dual_u = -st.r;
    a.dual_s = -st.sigma;
    rhs_data_.stages[static_cast<std::size_t>(i) + 1].eq = -st.d;
    a.ineq_soft = -st.c;
    a.ineq_hard = -st.h;
    a.ineq_lb = -b.lb;
    a.ineq_ub = b.ub;
  }
  auto& a = rhs_data_.stages[static_cast<std::size_t>(n)];
  a.dual_x = -p.terminal.q;
  a.dual_s = -p.terminal.sigma;
  a.ineq_soft = -p.terminal.c;
  a.ineq_hard = -p.terminal.h;
  for (auto& st : rhs_data_.stages) {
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
    const auto& b = masks_.stages[i];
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
    a.comp_slack = sigma_mu * b.slack_bound - r.comp_slack;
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
  linsys_.solve(p, masks_, v_, a, &sol1_);
  const double dtau = (a.gap - a.comp_tau / v_.tau - phi(p, sol1_)) / denominator_;
  if (!std::isfinite(dtau)) return false;
  d->assign_sum(sol1_, dtau, sol2_);
  d->tau = dtau;
  d->kappa = (a.comp_tau - v_.kappa * dtau) / v_.tau;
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
    const auto& b = masks_.stages[static_cast<std::size_t>(i)];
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

// The dtau-direction sol2 = K^-1 (-q, -f, -b, 0), same for both steps, and the denominator of
// dtau. Near the solution sol2 is close to the ray v / tau (the embedding is homogeneous), and
// solving for it directly would lose its margins to cancellation (dt2 = -b - C dz2 with
// lam/t huge). Since K (v / tau) = (r_dual/tau - q, r_eq/tau - f, r_ineq/tau - b, 2 t.*lam/tau),
// sol2 = v / tau + delta with K delta = -(r_dual, r_eq, r_ineq, 2 t.*lam) / tau, delta small.
// The denominator phi(sol2) - z'Pz/tau^2 - kappa/tau equals, by the Newton system,
// -(||dz2 - z/tau||_P^2 + sum lam/t dt2^2 + kappa/tau) = -(||delta_z||_P^2 + ... ) < 0.
template <int NX, int NU>
void IpmSolver<NX, NU>::tau_direction(const Problem<NX, NU>& p) {
  const double inv_tau = 1.0 / v_.tau;
  for (std::size_t i = 0; i < rhs_ray_.stages.size(); ++i) {
    const auto& r = res_.r.stages[i];
    auto& a = rhs_ray_.stages[i];
    a.dual_x = -inv_tau * r.dual_x;
    a.dual_u = -inv_tau * r.dual_u;
    a.dual_s = -inv_tau * r.dual_s;
    a.eq = -inv_tau * r.eq;
    a.ineq_soft = -inv_tau * r.ineq_soft;
    a.ineq_hard = -inv_tau * r.ineq_hard;
    a.ineq_lb = -inv_tau * r.ineq_lb;
    a.ineq_ub = -inv_tau * r.ineq_ub;
    a.comp_soft = -2.0 * inv_tau * r.comp_soft;
    a.comp_slack = -2.0 * inv_tau * r.comp_slack;
    a.comp_hard = -2.0 * inv_tau * r.comp_hard;
    a.comp_lb = -2.0 * inv_tau * r.comp_lb;
    a.comp_ub = -2.0 * inv_tau * r.comp_ub;
  }
  linsys_.solve(p, masks_, v_, rhs_ray_, &ray_offset_);
  sol2_.assign_sum(ray_offset_, inv_tau, v_);
  const int n = p.horizon();
  const auto diag = [](const Eigen::VectorXd& l, const Eigen::VectorXd& t, const Eigen::VectorXd& dt) {
    return (l.array() * dt.array().square() / t.array()).sum();
  };
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const auto& vi = v_.stages[k];
    const auto& m = masks_.stages[k];
    const auto& e = ray_offset_.stages[k];
    auto& di = sol2_.stages[k];
    // Dormant bound margins are no part of the ray.
    di.t_lb = m.has_lb.cwiseProduct(di.t_lb);
    di.t_ub = m.has_ub.cwiseProduct(di.t_ub);
    const Eigen::VectorXd& rs = i < n ? p.stages[k].rs : p.terminal.rs;
    sum += (rs.array() * e.s.array().square()).sum();
    sum +=
        diag(vi.lam_soft, vi.t_soft, di.t_soft) + diag(vi.lam_hard, vi.t_hard, di.t_hard) +
        ((m.slack_bound.array() > 0.0).select(vi.lam_slack.array() * di.s.array().square() / vi.s.array(), 0.0)).sum();
    if (i < n) {
      const auto& st = p.stages[k];
      sum += e.x.dot(st.Q * e.x) + 2.0 * e.u.dot(st.S * e.x) + e.u.dot(st.R * e.u);
      sum += (vi.lam_lb.array() * di.t_lb.array().square() / vi.t_lb.array()).sum() +
             (vi.lam_ub.array() * di.t_ub.array().square() / vi.t_ub.array()).sum();
    } else {
      sum += e.x.dot(p.terminal.Q * e.x);
    }
  }
  denominator_ = -(sum + v_.kappa * inv_tau);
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
