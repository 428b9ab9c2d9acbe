#pragma once
// Dense reference for the structured QP: the whole problem stacked into one dense QP
//   min 1/2 z'Hz + g'z  s.t.  Aeq z = beq,  C z <= d,     z = (x_0..x_N, u_0..u_{N-1}, s_0..s_N)
// and solved in two phases that share no code with the Riccati solver:
//  1. a plain primal-dual (Mehrotra) interior-point method on the full KKT matrix (PartialPivLU),
//     run until its active set is evident;
//  2. an active-set polish: the equality-constrained KKT system of the rows active at that point
//     solved directly (PartialPivLU and iterative refinement), rows with a negative multiplier
//     dropped and violated rows added until every KKT condition holds to `tolerance`.
// Phase 2 makes the reference exact to rounding (an interior point is off the solution by about
// its margins, ~sqrt(mu) on degenerate rows such as s >= 0 of an inactive soft row with
// sigma = 0); `converged` means the polished point passed the KKT check.
#include "common/control/qp/qp_problem.h"

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <limits>
#include <vector>

namespace fg::control::qp::testing {

struct DenseQp {
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  Eigen::MatrixXd Aeq;
  Eigen::VectorXd beq;
  Eigen::SparseMatrix<double, Eigen::RowMajor> C;
  Eigen::VectorXd d;
};

struct DenseResult {
  bool converged = false;      // the returned point meets the KKT conditions to `tolerance`
  int iterations = 0;          // interior-point iterations
  int active_set_changes = 0;  // rows added or dropped by the polish
  Eigen::VectorXd z, y, lam;   // solution, equality and inequality multipliers
  double objective = 0.0;
  double kkt = 0.0;  // largest relative KKT residual of (z, y, lam)
};

DenseResult solve_dense(const DenseQp& qp, double tolerance = 1e-12, int max_iterations = 200);

// Offsets of the stage blocks in z.
struct DenseLayout {
  std::vector<int> x, u, s;
  int size = 0;
};

template <int NX, int NU>
DenseQp to_dense(const Problem<NX, NU>& p, DenseLayout* layout) {
  const int n = p.horizon();
  DenseLayout& lay = *layout;
  lay = DenseLayout{};
  int k = 0;
  for (int i = 0; i <= n; ++i, k += NX) lay.x.push_back(k);
  for (int i = 0; i < n; ++i, k += NU) lay.u.push_back(k);
  for (int i = 0; i <= n; ++i) {
    lay.s.push_back(k);
    k += static_cast<int>(i < n ? p.stages[static_cast<std::size_t>(i)].c.size() : p.terminal.c.size());
  }
  lay.size = k;

  DenseQp qp;
  qp.H = Eigen::MatrixXd::Zero(k, k);
  qp.g = Eigen::VectorXd::Zero(k);
  qp.Aeq = Eigen::MatrixXd::Zero(NX * (n + 1), k);
  qp.beq = Eigen::VectorXd::Zero(NX * (n + 1));
  std::vector<Eigen::Triplet<double>> c_entries;
  std::vector<double> d_entries;
  int row = 0;
  const auto add_row = [&](double rhs) {
    d_entries.push_back(rhs);
    return row++;
  };
  const auto add_soft = [&](int xs, int us, int ss, const RowBlock<NX>& E, const RowBlock<NU>* L,
                            const Eigen::VectorXd& c, const Eigen::VectorXd& rs, const Eigen::VectorXd& sigma) {
    for (int j = 0; j < c.size(); ++j) {
      qp.H(ss + j, ss + j) = rs(j);
      qp.g(ss + j) = sigma(j);
      const int r = add_row(-c(j));  // E x + L u - s <= -c
      for (int a = 0; a < NX; ++a) c_entries.emplace_back(r, xs + a, E(j, a));
      if (L != nullptr) {
        for (int a = 0; a < NU; ++a) c_entries.emplace_back(r, us + a, (*L)(j, a));
      }
      c_entries.emplace_back(r, ss + j, -1.0);
      c_entries.emplace_back(add_row(0.0), ss + j, -1.0);  // -s <= 0
    }
  };
  const auto add_hard = [&](int xs, int us, const RowBlock<NX>& G, const RowBlock<NU>* Hm, const Eigen::VectorXd& h) {
    for (int j = 0; j < h.size(); ++j) {
      const int r = add_row(-h(j));
      for (int a = 0; a < NX; ++a) c_entries.emplace_back(r, xs + a, G(j, a));
      if (Hm != nullptr) {
        for (int a = 0; a < NU; ++a) c_entries.emplace_back(r, us + a, (*Hm)(j, a));
      }
    }
  };
  qp.Aeq.block<NX, NX>(0, 0).setIdentity();
  qp.beq.head<NX>() = p.x0;
  for (int i = 0; i < n; ++i) {
    const auto& st = p.stages[static_cast<std::size_t>(i)];
    const int xs = lay.x[static_cast<std::size_t>(i)];
    const int us = lay.u[static_cast<std::size_t>(i)];
    qp.H.block<NX, NX>(xs, xs) = st.Q;
    qp.H.block<NU, NX>(us, xs) = st.S;
    qp.H.block<NX, NU>(xs, us) = st.S.transpose();
    qp.H.block<NU, NU>(us, us) = st.R;
    qp.g.segment<NX>(xs) = st.q;
    qp.g.segment<NU>(us) = st.r;
    // A x_i + B u_i - x_{i+1} = -d_i
    const int er = NX * (i + 1);
    qp.Aeq.block<NX, NX>(er, xs) = st.A;
    qp.Aeq.block<NX, NU>(er, us) = st.B;
    qp.Aeq.block<NX, NX>(er, lay.x[static_cast<std::size_t>(i) + 1]) = -Eigen::Matrix<double, NX, NX>::Identity();
    qp.beq.segment<NX>(er) = -st.d;
    for (int a = 0; a < NU; ++a) {
      if (st.lb(a) > -std::numeric_limits<double>::infinity()) c_entries.emplace_back(add_row(-st.lb(a)), us + a, -1.0);
      if (st.ub(a) < std::numeric_limits<double>::infinity()) c_entries.emplace_back(add_row(st.ub(a)), us + a, 1.0);
    }
    add_soft(xs, us, lay.s[static_cast<std::size_t>(i)], st.E, &st.L, st.c, st.rs, st.sigma);
    add_hard(xs, us, st.G, &st.H, st.h);
  }
  const auto& tn = p.terminal;
  const int xn = lay.x[static_cast<std::size_t>(n)];
  qp.H.block<NX, NX>(xn, xn) = tn.Q;
  qp.g.segment<NX>(xn) = tn.q;
  add_soft(xn, 0, lay.s[static_cast<std::size_t>(n)], tn.E, nullptr, tn.c, tn.rs, tn.sigma);
  add_hard(xn, 0, tn.G, nullptr, tn.h);
  qp.C.resize(row, k);
  qp.C.setFromTriplets(c_entries.begin(), c_entries.end());
  qp.d = Eigen::Map<const Eigen::VectorXd>(d_entries.data(), static_cast<Eigen::Index>(d_entries.size()));
  return qp;
}

}  // namespace fg::control::qp::testing
