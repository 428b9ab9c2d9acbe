#pragma once
// Random stage-structured QPs (seeded) and an independent check of the KKT conditions of a
// returned Solution, written from the problem statement of qp_problem.h only.
#include "common/control/qp/qp_problem.h"
#include "common/control/qp/qp_types.h"

#include <Eigen/Core>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace fg::control::qp::testing {

struct RandomQpOptions {
  int horizon = 10;
  int soft_rows = 4;                                       // every stage, terminal included
  int hard_rows = 0;                                       // every stage i < N (feasible by construction)
  double bound = std::numeric_limits<double>::infinity();  // |u| <~ bound
  bool some_infinite_bounds = false;                       // one side of some inputs unbounded
  bool active_soft = true;                                 // row offsets that make slacks > 0 at the optimum
  bool soft_on_u = true;                                   // L != 0
  bool linear_slack_cost = true;
  bool singular_Q = false;  // Q with zero rows/columns (zero diagonal entries)
};

template <int NX, int NU>
Problem<NX, NU> random_qp(unsigned seed, const RandomQpOptions& o) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const auto randn = [&](int rows, int cols) {
    Eigen::MatrixXd m(rows, cols);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) m(i, j) = normal(gen);
    }
    return m;
  };
  const int n = o.horizon;
  Problem<NX, NU> p(Dimensions{std::vector<int>(static_cast<std::size_t>(n) + 1, o.soft_rows), [&] {
                                 std::vector<int> h(static_cast<std::size_t>(n) + 1, o.hard_rows);
                                 h.back() = 0;
                                 return h;
                               }()});
  p.x0 = randn(NX, 1);
  constexpr int nz = NX + NU;
  Eigen::Matrix<double, NX, 1> x = p.x0;
  for (int i = 0; i < n; ++i) {
    auto& st = p.stages[static_cast<std::size_t>(i)];
    const Eigen::MatrixXd orth = Eigen::HouseholderQR<Eigen::MatrixXd>(randn(NX, NX)).householderQ();
    st.A = 0.97 * orth + 0.03 * randn(NX, NX);
    st.B = 0.5 * randn(NX, NU);
    st.d = 0.1 * randn(NX, 1);
    const Eigen::MatrixXd W = randn(nz + 1, nz);
    Eigen::MatrixXd H = W.transpose() * W / nz;
    if (o.singular_Q) {
      for (int a = 0; a < NX; a += 2) {
        H.row(a).setZero();
        H.col(a).setZero();
      }
    }
    H.bottomRightCorner(NU, NU) += 0.1 * Eigen::MatrixXd::Identity(NU, NU);
    st.Q = H.topLeftCorner(NX, NX);
    st.S = H.bottomLeftCorner(NU, NX);
    st.R = H.bottomRightCorner(NU, NU);
    st.q = randn(NX, 1);
    st.r = randn(NU, 1);
    for (int a = 0; a < NU; ++a) {
      if (std::isfinite(o.bound)) {
        st.lb(a) = -o.bound * (0.5 + uniform(gen));
        st.ub(a) = o.bound * (0.5 + uniform(gen));
        if (o.some_infinite_bounds && (i + a) % 3 == 0) st.lb(a) = -std::numeric_limits<double>::infinity();
        if (o.some_infinite_bounds && (i + a) % 3 == 1) st.ub(a) = std::numeric_limits<double>::infinity();
      }
    }
    st.E = randn(o.soft_rows, NX);
    st.L = o.soft_on_u ? Eigen::MatrixXd(0.5 * randn(o.soft_rows, NU)) : Eigen::MatrixXd::Zero(o.soft_rows, NU);
    for (int j = 0; j < o.soft_rows; ++j) {
      st.c(j) = (o.active_soft ? 0.5 : -50.0) + 0.3 * normal(gen);
      st.rs(j) = 1.0 + 9.0 * uniform(gen);
      st.sigma(j) = o.linear_slack_cost ? uniform(gen) : 0.0;
    }
    // Hard rows are met with margins in [0, 0.5] by a reference input inside the bounds.
    Eigen::Matrix<double, NU, 1> u_ref;
    for (int a = 0; a < NU; ++a) {
      const double lo = std::isfinite(st.lb(a)) ? st.lb(a) : -1.0;
      const double hi = std::isfinite(st.ub(a)) ? st.ub(a) : 1.0;
      u_ref(a) = lo + (hi - lo) * (0.25 + 0.5 * uniform(gen));
    }
    st.G = randn(o.hard_rows, NX);
    st.H = 0.5 * randn(o.hard_rows, NU);
    for (int j = 0; j < o.hard_rows; ++j) {
      st.h(j) = -(st.G.row(j).dot(x) + st.H.row(j).dot(u_ref)) - 0.5 * uniform(gen);
    }
    x = st.A * x + st.B * u_ref + st.d;
  }
  const Eigen::MatrixXd W = randn(NX + 1, NX);
  p.terminal.Q = W.transpose() * W / NX;
  p.terminal.q = randn(NX, 1);
  p.terminal.E = randn(o.soft_rows, NX);
  for (int j = 0; j < o.soft_rows; ++j) {
    p.terminal.c(j) = (o.active_soft ? 0.5 : -50.0) + 0.3 * normal(gen);
    p.terminal.rs(j) = 1.0 + 9.0 * uniform(gen);
    p.terminal.sigma(j) = o.linear_slack_cost ? uniform(gen) : 0.0;
  }
  return p;
}

// A terminal hard row g'x_N + h <= 0 against the reachable set of x_N (x_0 = x0, the dynamics, the
// finite input bounds of `p`): min g'x_N over it is m, and h = gap - m. gap > 0: no input sequence
// meets the row, by `gap` (the input bounds of `p` must be finite).
template <int NX, int NU>
Problem<NX, NU> with_terminal_row(Problem<NX, NU> p, unsigned seed, double gap) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Matrix<double, NX, 1> g;
  for (int a = 0; a < NX; ++a) g(a) = normal(gen);
  // Backwards: c_j = B_j' Phi' g with Phi = A_{N-1} ... A_{j+1}; g'x_N = g'Phi x0 + sum g'Phi d_j + sum c_j'u_j.
  Eigen::Matrix<double, NX, 1> w = g;  // Phi' g
  double m = 0.0;
  for (int i = p.horizon() - 1; i >= 0; --i) {
    const auto& st = p.stages[static_cast<std::size_t>(i)];
    const Eigen::Matrix<double, NU, 1> cu = st.B.transpose() * w;
    m += w.dot(st.d);
    for (int a = 0; a < NU; ++a) m += std::min(cu(a) * st.lb(a), cu(a) * st.ub(a));
    w = st.A.transpose() * w;
  }
  m += w.dot(p.x0);
  p.terminal.G = RowBlock<NX>(1, NX);
  p.terminal.G.row(0) = g.transpose();
  p.terminal.h = Eigen::VectorXd::Constant(1, gap - m);
  return p;
}

// Relative violation of each KKT condition of the QP at a returned point.
struct KktError {
  double stationarity = 0.0;
  double primal = 0.0;           // equalities and inequalities (positive part)
  double dual_sign = 0.0;        // negative part of the multipliers
  double complementarity = 0.0;  // max |lam * row value|
  double max() const { return std::max({stationarity, primal, dual_sign, complementarity}); }
};

template <int NX, int NU>
KktError kkt_error(const Problem<NX, NU>& p, const Solution<NX, NU>& s) {
  const int n = p.horizon();
  double stat = 0.0, stat_scale = 0.0, prim = 0.0, prim_scale = 0.0, sign = 0.0, comp = 0.0;
  const auto inf = [](const auto& v) { return v.size() > 0 ? v.cwiseAbs().maxCoeff() : 0.0; };
  const auto note_terms = [&](double& scale, const auto&... terms) { scale = std::max({scale, inf(terms)...}); };
  const auto pair = [&](const Eigen::VectorXd& row, const Eigen::VectorXd& lam) {  // row <= 0, lam >= 0
    for (Eigen::Index j = 0; j < row.size(); ++j) {
      prim = std::max(prim, row(j));
      sign = std::max(sign, -lam(j));
      comp = std::max(comp, std::abs(lam(j) * row(j)));
    }
  };
  Eigen::VectorXd e0 = s.x[0] - p.x0;
  prim = std::max(prim, inf(e0));
  note_terms(prim_scale, p.x0, s.x[0]);
  for (int i = 0; i <= n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const bool last = i == n;
    const auto& E = last ? p.terminal.E : p.stages[k].E;
    const auto& G = last ? p.terminal.G : p.stages[k].G;
    const auto& Q = last ? p.terminal.Q : p.stages[k].Q;
    const auto& q = last ? p.terminal.q : p.stages[k].q;
    const auto& c = last ? p.terminal.c : p.stages[k].c;
    const auto& h = last ? p.terminal.h : p.stages[k].h;
    const auto& rs = last ? p.terminal.rs : p.stages[k].rs;
    const auto& sigma = last ? p.terminal.sigma : p.stages[k].sigma;
    Eigen::Matrix<double, NU, 1> u = Eigen::Matrix<double, NU, 1>::Zero();
    if (!last) u = s.u[k];
    Eigen::VectorXd soft_row = E * s.x[k] + c - s.s[k];
    Eigen::VectorXd hard_row = G * s.x[k] + h;
    const Eigen::Matrix<double, NX, 1> Qx = Q * s.x[k];
    const Eigen::VectorXd Et = E.transpose() * s.lam_soft[k];
    const Eigen::VectorXd Gt = G.transpose() * s.lam_hard[k];
    Eigen::Matrix<double, NX, 1> gx = Qx + q - s.y[k] + Et + Gt;
    note_terms(stat_scale, Qx, q, s.y[k], Et, Gt);
    if (!last) {
      const auto& st = p.stages[k];
      const Eigen::VectorXd Lu = st.L * u, Hu = st.H * u;
      soft_row += Lu;
      hard_row += Hu;
      const Eigen::Matrix<double, NX, 1> Stu = st.S.transpose() * u, Aty = st.A.transpose() * s.y[k + 1];
      gx += Stu + Aty;
      const Eigen::Matrix<double, NU, 1> Sx = st.S * s.x[k], Ru = st.R * u, Bty = st.B.transpose() * s.y[k + 1];
      const Eigen::VectorXd Lt = st.L.transpose() * s.lam_soft[k], Ht = st.H.transpose() * s.lam_hard[k];
      const Eigen::Matrix<double, NU, 1> gu = Sx + Ru + st.r + Bty + Lt + Ht - s.lam_lb[k] + s.lam_ub[k];
      stat = std::max(stat, inf(gu));
      note_terms(stat_scale, Stu, Aty, Sx, Ru, st.r, Bty, Lt, Ht, s.lam_lb[k], s.lam_ub[k]);
      const Eigen::Matrix<double, NX, 1> Ax = st.A * s.x[k], Bu = st.B * u;
      prim = std::max(prim, inf(Eigen::Matrix<double, NX, 1>(Ax + Bu + st.d - s.x[k + 1])));
      note_terms(prim_scale, Ax, Bu, st.d, s.x[k + 1], Lu, Hu);
      for (int a = 0; a < NU; ++a) {
        Eigen::VectorXd row(1), lam(1);
        if (std::isfinite(st.lb(a))) {
          row(0) = st.lb(a) - u(a);
          lam(0) = s.lam_lb[k](a);
          pair(row, lam);
          note_terms(prim_scale, Eigen::VectorXd::Constant(1, st.lb(a)));
        } else if (s.lam_lb[k](a) != 0.0) {
          sign = std::numeric_limits<double>::infinity();
        }
        if (std::isfinite(st.ub(a))) {
          row(0) = u(a) - st.ub(a);
          lam(0) = s.lam_ub[k](a);
          pair(row, lam);
          note_terms(prim_scale, Eigen::VectorXd::Constant(1, st.ub(a)));
        } else if (s.lam_ub[k](a) != 0.0) {
          sign = std::numeric_limits<double>::infinity();
        }
      }
    }
    stat = std::max(stat, inf(gx));
    const Eigen::VectorXd gs = rs.cwiseProduct(s.s[k]) + sigma - s.lam_soft[k] - s.lam_slack[k];
    stat = std::max(stat, inf(gs));
    note_terms(stat_scale, Eigen::VectorXd(rs.cwiseProduct(s.s[k])), sigma, s.lam_soft[k], s.lam_slack[k]);
    note_terms(prim_scale, Eigen::VectorXd(E * s.x[k]), c, s.s[k], Eigen::VectorXd(G * s.x[k]), h);
    pair(soft_row, s.lam_soft[k]);
    pair(Eigen::VectorXd(-s.s[k]), s.lam_slack[k]);
    pair(hard_row, s.lam_hard[k]);
  }
  KktError e;
  e.stationarity = stat / (1.0 + stat_scale);
  e.primal = prim / (1.0 + prim_scale);
  e.dual_sign = sign;
  e.complementarity = comp / (1.0 + std::abs(s.objective));
  return e;
}

// QP cost of a point, from the problem statement.
template <int NX, int NU>
double cost(const Problem<NX, NU>& p, const Solution<NX, NU>& s) {
  double f = 0.0;
  for (int i = 0; i < p.horizon(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const auto& st = p.stages[k];
    f += 0.5 * s.x[k].dot(st.Q * s.x[k]) + s.u[k].dot(st.S * s.x[k]) + 0.5 * s.u[k].dot(st.R * s.u[k]) +
         st.q.dot(s.x[k]) + st.r.dot(s.u[k]) + 0.5 * s.s[k].dot(st.rs.cwiseProduct(s.s[k])) + st.sigma.dot(s.s[k]);
  }
  const auto k = static_cast<std::size_t>(p.horizon());
  f += 0.5 * s.x[k].dot(p.terminal.Q * s.x[k]) + p.terminal.q.dot(s.x[k]) +
       0.5 * s.s[k].dot(p.terminal.rs.cwiseProduct(s.s[k])) + p.terminal.sigma.dot(s.s[k]);
  return f;
}

}  // namespace fg::control::qp::testing
