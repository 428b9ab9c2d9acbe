#pragma once
// Data of the stage-structured QP (32) solved by fg::control::qp::IpmSolver.
//
//   min  sum_{i<N} 1/2 [x;u]' [Q S'; S R] [x;u] + q'x + r'u  +  1/2 x_N' Q_N x_N + q_N' x_N
//        + sum_{i<=N} 1/2 s_i' diag(rs_i) s_i + sigma_i' s_i
//   s.t. x_0 = x0                                   (32b)
//        x_{i+1} = A_i x_i + B_i u_i + d_i          (32c)
//        lb_i <= u_i <= ub_i                        (box input bounds, entries may be +-inf)
//        E_i x_i + L_i u_i + c_i <= s_i, s_i >= 0   (soft rows (32d) with slack, stage N: L absent)
//        G_i x_i + H_i u_i + h_i <= 0               (hard rows, usually none; stage N: H absent)
//
// The cost must be convex ([Q S'; S R] >= 0, Q_N >= 0, rs >= 0); this is not checked beyond the
// factorisations of the solver.
#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <vector>

namespace fg::control::qp {

template <int Rows, int Cols>
using Mat = Eigen::Matrix<double, Rows, Cols>;
template <int Rows>
using Vec = Eigen::Matrix<double, Rows, 1>;
// A run-time number of rows, each over a fixed number of variables (row-major: one row per
// constraint is contiguous).
template <int Cols>
using RowBlock = Eigen::Matrix<double, Eigen::Dynamic, Cols, Cols == 1 ? Eigen::ColMajor : Eigen::RowMajor>;

// Number of soft and hard rows of each stage i = 0..N (entry N is the terminal stage).
struct Dimensions {
  std::vector<int> soft_rows;
  std::vector<int> hard_rows;

  int horizon() const { return static_cast<int>(soft_rows.size()) - 1; }
  bool valid() const;
  bool operator==(const Dimensions& other) const {
    return soft_rows == other.soft_rows && hard_rows == other.hard_rows;
  }
  bool operator!=(const Dimensions& other) const { return !(*this == other); }
  // The same row counts at every stage, terminal included.
  static Dimensions uniform(int horizon, int soft_rows, int hard_rows = 0);
};

// Stage i < N. Every field is zero after construction except lb = -inf, ub = +inf.
template <int NX, int NU>
struct Stage {
  Mat<NX, NX> Q = Mat<NX, NX>::Zero();
  Mat<NU, NX> S = Mat<NU, NX>::Zero();
  Mat<NU, NU> R = Mat<NU, NU>::Zero();
  Vec<NX> q = Vec<NX>::Zero();
  Vec<NU> r = Vec<NU>::Zero();
  Mat<NX, NX> A = Mat<NX, NX>::Zero();
  Mat<NX, NU> B = Mat<NX, NU>::Zero();
  Vec<NX> d = Vec<NX>::Zero();
  Vec<NU> lb;
  Vec<NU> ub;
  // Soft rows E x + L u + c <= s, s >= 0, slack cost 1/2 s' diag(rs) s + sigma' s.
  RowBlock<NX> E;
  RowBlock<NU> L;
  Eigen::VectorXd c;
  Eigen::VectorXd rs;
  Eigen::VectorXd sigma;
  // Hard rows G x + H u + h <= 0.
  RowBlock<NX> G;
  RowBlock<NU> H;
  Eigen::VectorXd h;

  Stage(int soft_rows, int hard_rows);
};

// Terminal stage N: cost on x_N and rows on x_N only.
template <int NX>
struct TerminalStage {
  Mat<NX, NX> Q = Mat<NX, NX>::Zero();
  Vec<NX> q = Vec<NX>::Zero();
  RowBlock<NX> E;
  Eigen::VectorXd c;
  Eigen::VectorXd rs;
  Eigen::VectorXd sigma;
  RowBlock<NX> G;
  Eigen::VectorXd h;

  TerminalStage(int soft_rows, int hard_rows);
};

template <int NX, int NU>
struct Problem {
  Vec<NX> x0 = Vec<NX>::Zero();
  std::vector<Stage<NX, NU>> stages;  // i = 0..N-1
  TerminalStage<NX> terminal;         // i = N

  explicit Problem(const Dimensions& dims);
  int horizon() const { return static_cast<int>(stages.size()); }
  // Row counts as held (what the solver checks against its own Dimensions).
  Dimensions dimensions() const;
};

// ---------------------------------------------------------------------------------------------
// Implementation.

template <int NX, int NU>
Stage<NX, NU>::Stage(int soft_rows, int hard_rows)
    : lb(Vec<NU>::Constant(-std::numeric_limits<double>::infinity())),
      ub(Vec<NU>::Constant(std::numeric_limits<double>::infinity())),
      E(RowBlock<NX>::Zero(soft_rows, NX)),
      L(RowBlock<NU>::Zero(soft_rows, NU)),
      c(Eigen::VectorXd::Zero(soft_rows)),
      rs(Eigen::VectorXd::Zero(soft_rows)),
      sigma(Eigen::VectorXd::Zero(soft_rows)),
      G(RowBlock<NX>::Zero(hard_rows, NX)),
      H(RowBlock<NU>::Zero(hard_rows, NU)),
      h(Eigen::VectorXd::Zero(hard_rows)) {}

template <int NX>
TerminalStage<NX>::TerminalStage(int soft_rows, int hard_rows)
    : E(RowBlock<NX>::Zero(soft_rows, NX)),
      c(Eigen::VectorXd::Zero(soft_rows)),
      rs(Eigen::VectorXd::Zero(soft_rows)),
      sigma(Eigen::VectorXd::Zero(soft_rows)),
      G(RowBlock<NX>::Zero(hard_rows, NX)),
      h(Eigen::VectorXd::Zero(hard_rows)) {}

template <int NX, int NU>
Problem<NX, NU>::Problem(const Dimensions& dims)
    : terminal(dims.soft_rows.empty() ? 0 : dims.soft_rows.back(), dims.hard_rows.empty() ? 0 : dims.hard_rows.back()) {
  stages.reserve(static_cast<std::size_t>(std::max(dims.horizon(), 0)));
  for (int i = 0; i < dims.horizon(); ++i) {
    stages.emplace_back(dims.soft_rows[static_cast<std::size_t>(i)], dims.hard_rows[static_cast<std::size_t>(i)]);
  }
}

template <int NX, int NU>
Dimensions Problem<NX, NU>::dimensions() const {
  Dimensions dims;
  for (const auto& stage : stages) {
    dims.soft_rows.push_back(static_cast<int>(stage.c.size()));
    dims.hard_rows.push_back(static_cast<int>(stage.h.size()));
  }
  dims.soft_rows.push_back(static_cast<int>(terminal.c.size()));
  dims.hard_rows.push_back(static_cast<int>(terminal.h.size()));
  return dims;
}

}  // namespace fg::control::qp
