#pragma once
// Settings, status and output of the structured QP solver.
#include "common/control/qp/qp_problem.h"

#include <Eigen/Core>

#include <vector>

namespace fg::control::qp {

enum class Status {
  kSolved,            // relative residuals <= Settings::tolerance
  kMaxIterations,     // Settings::max_iterations reached first
  kPrimalInfeasible,  // Farkas certificate found (the multipliers of Solution hold it)
  kDualInfeasible,    // the cost is unbounded below (x, u of Solution hold the descent ray)
  kNumericalFailure,  // non-finite data, or a factorisation / step that failed
  kInvalidInput,      // sizes that do not match, lb > ub, rs < 0 or sigma < 0
};

const char* to_string(Status status);

struct Settings {
  int max_iterations = 25;
  // Stop when the relative stationarity, dynamics, inequality and complementarity residuals
  // (see Residuals) are all below this.
  double tolerance = 1e-8;
  // A Farkas certificate (y, lambda) with f'y + b'lambda = 1 is accepted when
  // ||F'y + C'lambda||_inf <= this: no feasible point with ||z||_1 < 1 / tolerance exists.
  // The same threshold applies to the ray of unboundedness.
  double infeasibility_tolerance = 1e-8;
  double step_fraction = 0.995;  // fraction to the boundary
  // Warm start: margins and multipliers are pushed to at least this (see IpmSolver::solve).
  double warm_start_margin = 1e-2;
  // delta = regularization * max(1, max diag R) is added to the diagonal of R + B'PB only when
  // its Cholesky factorisation fails or has a squared pivot <= delta (R >= 0 without bounds).
  double regularization = 1e-10;
};

// Residuals of the KKT conditions of the returned point (infinity norms, gap for complementarity).
// Relative: stationarity / (1 + max(||(q, r, sigma)||, ||P z||, ||F'y + C'lam||)),
// dynamics / (1 + max(||(x0, d)||, ||A x||, ||B u||, ||x||)),
// inequality / (1 + max(||(c, h, lb, ub)||, ||C z||, ||t||)), and complementarity: the larger of
// gap / max(1, |cost|) and the natural residual max min(t, lam) / (1 + max(||(c, h, lb, ub)||,
// ||(q, r, sigma)||)) (the gap alone allows margins ~ sqrt(gap) on rows with small multipliers).
struct Residuals {
  double stationarity = 0.0;     // gradient of the Lagrangian in x, u, s
  double dynamics = 0.0;         // x_0 = x0 and (32c)
  double inequality = 0.0;       // row + margin of every inequality (margins >= 0 by construction)
  double complementarity = 0.0;  // duality gap (sum of margin * multiplier) and natural residual
};

// Solution and multipliers, with the sign convention of the Lagrangian
//   cost + y_0'(x0 - x_0) + sum y_{i+1}'(A x_i + B u_i + d_i - x_{i+1})
//        + lam_lb'(lb - u) + lam_ub'(u - ub) + lam_soft'(E x + L u + c - s) - lam_slack's
//        + lam_hard'(G x + H u + h),
// all inequality multipliers >= 0 (zero for infinite bounds).
template <int NX, int NU>
struct Solution {
  std::vector<Vec<NX>> x;                  // 0..N
  std::vector<Vec<NU>> u;                  // 0..N-1
  std::vector<Vec<NX>> y;                  // costates 0..N (y_0: initial condition)
  std::vector<Eigen::VectorXd> s;          // slacks of the soft rows, 0..N
  std::vector<Eigen::VectorXd> lam_soft;   // soft rows, 0..N
  std::vector<Eigen::VectorXd> lam_slack;  // s >= 0, 0..N
  std::vector<Eigen::VectorXd> lam_hard;   // hard rows, 0..N
  std::vector<Vec<NU>> lam_lb;             // 0..N-1
  std::vector<Vec<NU>> lam_ub;             // 0..N-1

  Status status = Status::kInvalidInput;
  int iterations = 0;
  double objective = 0.0;
  Residuals residuals;           // relative (what the stopping test uses)
  Residuals absolute_residuals;  // unscaled
  int regularizations = 0;       // factorisations that needed the regularisation of Settings

  Solution() = default;
  explicit Solution(const Dimensions& dims) { resize(dims); }
  void resize(const Dimensions& dims);
  bool fits(const Dimensions& dims) const;
};

template <int NX, int NU>
void Solution<NX, NU>::resize(const Dimensions& dims) {
  const auto n = static_cast<std::size_t>(dims.horizon());
  x.assign(n + 1, Vec<NX>::Zero());
  y.assign(n + 1, Vec<NX>::Zero());
  u.assign(n, Vec<NU>::Zero());
  lam_lb.assign(n, Vec<NU>::Zero());
  lam_ub.assign(n, Vec<NU>::Zero());
  s.resize(n + 1);
  lam_soft.resize(n + 1);
  lam_slack.resize(n + 1);
  lam_hard.resize(n + 1);
  for (std::size_t i = 0; i <= n; ++i) {
    s[i].setZero(dims.soft_rows[i]);
    lam_soft[i].setZero(dims.soft_rows[i]);
    lam_slack[i].setZero(dims.soft_rows[i]);
    lam_hard[i].setZero(dims.hard_rows[i]);
  }
}

template <int NX, int NU>
bool Solution<NX, NU>::fits(const Dimensions& dims) const {
  const auto n = static_cast<std::size_t>(dims.horizon());
  if (x.size() != n + 1 || y.size() != n + 1 || u.size() != n || lam_lb.size() != n || lam_ub.size() != n ||
      s.size() != n + 1 || lam_soft.size() != n + 1 || lam_slack.size() != n + 1 || lam_hard.size() != n + 1) {
    return false;
  }
  for (std::size_t i = 0; i <= n; ++i) {
    if (s[i].size() != dims.soft_rows[i] || lam_soft[i].size() != dims.soft_rows[i] ||
        lam_slack[i].size() != dims.soft_rows[i] || lam_hard[i].size() != dims.hard_rows[i]) {
      return false;
    }
  }
  return true;
}

}  // namespace fg::control::qp
