#pragma once
// Structured solver of the Newton system of the interior-point method (docs/QP-NOTES.md, steps 1-2):
//
//   P dz + F'dy + C'dlam = a_dual     (stationarity; s part: rs .* ds - dlam_soft - dlam_slack)
//   F dz                 = a_eq       (x_0 row and (32c))
//   C dz + dt            = a_ineq     (every inequality; s >= 0 is its own margin: dt = ds)
//   lam .* dt + t .* dlam = a_comp
//
// Step 1: (t, lam) of every row and the slack s of every soft row are eliminated stage by stage in
// closed form (diagonal equations), which leaves an equality-constrained QP of the same stage shape
// with Hessian [Q S'; S R] + [E L]'D~[E L] + [G H]'D_h[G H] + diag(D_lb + D_ub) (soft-constraint
// condensing as in HPIPM): the recursion never grows with the rows or the slacks.
// Step 2: backward Riccati recursion with a Cholesky factorisation of R + B'PB (NU x NU), then a
// forward sweep and the recovery of the eliminated quantities.
#include "common/control/qp/qp_masks.h"
#include "common/control/qp/qp_problem.h"
#include "common/control/qp/qp_residual.h"
#include "common/control/qp/qp_variable.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <vector>

namespace fg::control::qp {

template <int NX, int NU>
class RiccatiSolver {
 public:
  explicit RiccatiSolver(const Dimensions& dims) {
    work_.reserve(dims.soft_rows.size());
    for (std::size_t i = 0; i < dims.soft_rows.size(); ++i) work_.emplace_back(dims.soft_rows[i], dims.hard_rows[i]);
  }

  // Factorise the Newton matrix at iterate v. Returns false if R + B'PB is not positive definite
  // even after the regularisation (relative size `regularization`, used only when needed).
  bool factor(const Problem<NX, NU>& p, const Masks<NX, NU>& masks, const Variable<NX, NU>& v, double regularization) {
    const int n = p.horizon();
    {
      // Terminal stage: P_N = Q_N + E'D~E + G'D_h G.
      const auto& tn = p.terminal;
      auto& w = work_[static_cast<std::size_t>(n)];
      eliminate_diagonals(tn.rs, masks.stages[static_cast<std::size_t>(n)].slack_bound,
                          v.stages[static_cast<std::size_t>(n)], w);
      w.P = tn.Q;
      condense(tn.E, nullptr, w.D_soft, &w.P, nullptr, nullptr);
      condense(tn.G, nullptr, w.D_hard, &w.P, nullptr, nullptr);
    }
    for (int i = n - 1; i >= 0; --i) {
      const auto& st = p.stages[static_cast<std::size_t>(i)];
      auto& w = work_[static_cast<std::size_t>(i)];
      const auto& next = work_[static_cast<std::size_t>(i) + 1];
      const auto& vi = v.stages[static_cast<std::size_t>(i)];
      eliminate_diagonals(st.rs, masks.stages[static_cast<std::size_t>(i)].slack_bound, vi, w);
      w.D_lb = vi.lam_lb.cwiseQuotient(vi.t_lb);
      w.D_ub = vi.lam_ub.cwiseQuotient(vi.t_ub);
      // Condensed stage Hessian (step 1).
      Mat<NX, NX> Qt = st.Q;
      Mat<NU, NX> St = st.S;
      Mat<NU, NU> Rt = st.R;
      Rt.diagonal() += w.D_lb + w.D_ub;
      const auto& m = masks.stages[static_cast<std::size_t>(i)];
      condense(st.E, m.soft_on_u ? &st.L : nullptr, w.D_soft, &Qt, &St, &Rt);
      condense(st.G, m.hard_on_u ? &st.H : nullptr, w.D_hard, &Qt, &St, &Rt);
      // Riccati step (step 2): Rbar = R~ + B'PB, Sbar = S~ + B'PA, K = -Rbar^-1 Sbar,
      // P = Q~ + A'PA + Sbar'K.
      const Mat<NX, NX> PA = next.P * st.A;
      const Mat<NX, NU> PB = next.P * st.B;
      Mat<NU, NU> Rbar = Rt;
      Rbar.noalias() += st.B.transpose() * PB;
      w.Sbar = St;
      w.Sbar.noalias() += PB.transpose() * st.A;
      if (!cholesky(st.R, Rbar, regularization, w)) return false;
      w.K = -w.llt.solve(w.Sbar);
      w.P = Qt;
      w.P.noalias() += st.A.transpose() * PA;
      w.P.noalias() += w.Sbar.transpose() * w.K;
      w.P = 0.5 * (w.P + w.P.transpose()).eval();
    }
    return true;
  }

  // Solve the Newton system for the right-hand side `a` with the factorisation at v.
  void solve(const Problem<NX, NU>& p, const Masks<NX, NU>& masks, const Variable<NX, NU>& v,
             const KktVector<NX, NU>& a, Variable<NX, NU>* d) {
    const int n = p.horizon();
    // Backward sweep: reduced right-hand sides (step 1) and p_i, k_i (step 2), with
    // dy_i = P_i dx_i + p_i and du_i = K_i dx_i + k_i.
    {
      const auto& tn = p.terminal;
      auto& w = work_[static_cast<std::size_t>(n)];
      const auto& an = a.stages[static_cast<std::size_t>(n)];
      Vec<NX> rho_x = an.dual_x;
      reduce_rows(tn.rs, masks.stages[static_cast<std::size_t>(n)].slack_bound, v.stages[static_cast<std::size_t>(n)],
                  an, w);
      if (w.gt_soft.size() > 0) rho_x.noalias() -= tn.E.transpose() * w.gt_soft;
      if (w.g_hard.size() > 0) rho_x.noalias() -= tn.G.transpose() * w.g_hard;
      w.p = -rho_x;
    }
    for (int i = n - 1; i >= 0; --i) {
      const auto& st = p.stages[static_cast<std::size_t>(i)];
      auto& w = work_[static_cast<std::size_t>(i)];
      const auto& next = work_[static_cast<std::size_t>(i) + 1];
      const auto& vi = v.stages[static_cast<std::size_t>(i)];
      const auto& ai = a.stages[static_cast<std::size_t>(i)];
      Vec<NX> rho_x = ai.dual_x;
      Vec<NU> rho_u = ai.dual_u;
      reduce_rows(st.rs, masks.stages[static_cast<std::size_t>(i)].slack_bound, vi, ai, w);
      const auto& m = masks.stages[static_cast<std::size_t>(i)];
      if (w.gt_soft.size() > 0) {
        rho_x.noalias() -= st.E.transpose() * w.gt_soft;
        if (m.soft_on_u) rho_u.noalias() -= st.L.transpose() * w.gt_soft;
      }
      if (w.g_hard.size() > 0) {
        rho_x.noalias() -= st.G.transpose() * w.g_hard;
        if (m.hard_on_u) rho_u.noalias() -= st.H.transpose() * w.g_hard;
      }
      // Bounds, C = -I (lower) and +I (upper): g = (a_comp - lam .* a_ineq) ./ t.
      w.g_lb = (ai.comp_lb - vi.lam_lb.cwiseProduct(ai.ineq_lb)).cwiseQuotient(vi.t_lb);
      w.g_ub = (ai.comp_ub - vi.lam_ub.cwiseProduct(ai.ineq_ub)).cwiseQuotient(vi.t_ub);
      rho_u += w.g_lb - w.g_ub;
      // v = p_{i+1} - P_{i+1} a_eq_{i+1}; k = Rbar^-1 (rho_u - B'v); p = Sbar'k + A'v - rho_x.
      const Vec<NX> vn = next.p - next.P * a.stages[static_cast<std::size_t>(i) + 1].eq;
      w.k = w.llt.solve(rho_u - st.B.transpose() * vn);
      w.p.noalias() = w.Sbar.transpose() * w.k;
      w.p.noalias() += st.A.transpose() * vn;
      w.p -= rho_x;
    }
    // Forward sweep: dx_0 = -a_eq_0, du = K dx + k, dx_{i+1} = A dx + B du - a_eq_{i+1}.
    Vec<NX> dx = -a.stages[0].eq;
    for (int i = 0; i < n; ++i) {
      const auto& st = p.stages[static_cast<std::size_t>(i)];
      const auto& b = masks.stages[static_cast<std::size_t>(i)];
      auto& w = work_[static_cast<std::size_t>(i)];
      const auto& vi = v.stages[static_cast<std::size_t>(i)];
      const auto& ai = a.stages[static_cast<std::size_t>(i)];
      auto& di = d->stages[static_cast<std::size_t>(i)];
      di.x = dx;
      di.u.noalias() = w.K * dx;
      di.u += w.k;
      di.y.noalias() = w.P * dx;
      di.y += w.p;
      recover_rows(st.E, b.soft_on_u ? &st.L : nullptr, st.G, b.hard_on_u ? &st.H : nullptr, b.slack_bound, vi, ai, w,
                   &di);
      di.lam_lb = w.g_lb - w.D_lb.cwiseProduct(di.u);
      di.t_lb = b.has_lb.cwiseProduct(ai.ineq_lb + di.u);
      di.lam_ub = w.g_ub + w.D_ub.cwiseProduct(di.u);
      di.t_ub = b.has_ub.cwiseProduct(ai.ineq_ub - di.u);
      dx = st.A * di.x + st.B * di.u - a.stages[static_cast<std::size_t>(i) + 1].eq;
    }
    {
      const auto& tn = p.terminal;
      auto& w = work_[static_cast<std::size_t>(n)];
      auto& dn = d->stages[static_cast<std::size_t>(n)];
      dn.x = dx;
      dn.y.noalias() = w.P * dx;
      dn.y += w.p;
      recover_rows(tn.E, nullptr, tn.G, nullptr, masks.stages[static_cast<std::size_t>(n)].slack_bound,
                   v.stages[static_cast<std::size_t>(n)], a.stages[static_cast<std::size_t>(n)], w, &dn);
    }
  }

  int regularizations() const { return regularizations_; }
  void reset_regularizations() { regularizations_ = 0; }

 private:
  struct StageWork {
    // Eliminated diagonals: soft rows D_s = lam/t, D_z = lam_slack/s, M^-1 = 1/(rs + D_s + D_z),
    // effective D~ = D_s (rs + D_z) / M; hard rows and bounds D = lam/t.
    Eigen::VectorXd D_soft, Ds, Dz, Minv, D_hard;
    Vec<NU> D_lb = Vec<NU>::Zero(), D_ub = Vec<NU>::Zero();
    Mat<NX, NX> P = Mat<NX, NX>::Zero();
    Mat<NU, NX> Sbar = Mat<NU, NX>::Zero(), K = Mat<NU, NX>::Zero();
    Eigen::LLT<Mat<NU, NU>> llt;
    Vec<NX> p = Vec<NX>::Zero();
    Vec<NU> k = Vec<NU>::Zero();
    // Per-solve vectors: g (soft), g + h (soft), D~-reduced g~ (soft), row products, g (hard).
    Eigen::VectorXd g_soft, gh_soft, gt_soft, w_soft, g_hard, w_hard;
    Vec<NU> g_lb = Vec<NU>::Zero(), g_ub = Vec<NU>::Zero();

    StageWork(int soft, int hard)
        : D_soft(Eigen::VectorXd::Zero(soft)),
          Ds(Eigen::VectorXd::Zero(soft)),
          Dz(Eigen::VectorXd::Zero(soft)),
          Minv(Eigen::VectorXd::Zero(soft)),
          D_hard(Eigen::VectorXd::Zero(hard)),
          llt(NU),
          g_soft(Eigen::VectorXd::Zero(soft)),
          gh_soft(Eigen::VectorXd::Zero(soft)),
          gt_soft(Eigen::VectorXd::Zero(soft)),
          w_soft(Eigen::VectorXd::Zero(soft)),
          g_hard(Eigen::VectorXd::Zero(hard)),
          w_hard(Eigen::VectorXd::Zero(hard)) {}
  };

  // Step 1, matrices: Q~ += E' diag(D) E, S~ += L' diag(D) E, R~ += L' diag(D) L, one rank-1
  // update per row (faster than a small GEMM with a run-time inner size). L == nullptr: rows on x
  // only, St and Rt untouched.
  static void condense(const RowBlock<NX>& E, const RowBlock<NU>* L, const Eigen::VectorXd& D, Mat<NX, NX>* Qt,
                       Mat<NU, NX>* St, Mat<NU, NU>* Rt) {
    for (Eigen::Index j = 0; j < D.size(); ++j) {
      const Vec<NX> e = E.row(j).transpose();
      const Vec<NX> de = D(j) * e;
      Qt->noalias() += de * e.transpose();
      if (L != nullptr) {
        const Vec<NU> l = L->row(j).transpose();
        St->noalias() += l * de.transpose();
        Rt->noalias() += (D(j) * l) * l.transpose();
      }
    }
  }

  // Step 1, matrices: the diagonal equations of (t_soft, lam_soft, s, lam_slack) and (t_hard,
  // lam_hard) at iterate vi.
  static void eliminate_diagonals(const Eigen::VectorXd& rs, const Eigen::VectorXd& slack_bound,
                                  const StageVariable<NX, NU>& vi, StageWork& w) {
    if (w.D_soft.size() > 0) {
      w.Ds = vi.lam_soft.cwiseQuotient(vi.t_soft);
      w.Dz = (slack_bound.array() > 0.0).select(vi.lam_slack.cwiseQuotient(vi.s), 0.0);
      w.Minv = (rs + w.Ds + w.Dz).cwiseInverse();
      w.D_soft = w.Ds.cwiseProduct(rs + w.Dz).cwiseProduct(w.Minv);
    }
    if (w.D_hard.size() > 0) w.D_hard = vi.lam_hard.cwiseQuotient(vi.t_hard);
  }

  // Step 1, vectors: with g = (a_comp - lam .* a_ineq) ./ t for a row and, for a soft row,
  // ds = (D_s w + g + h) / M with h = a_comp_slack ./ s + a_dual_s, the row's multiplier is
  // dlam = D~ w + g~, g~ = ((rs + D_z) g - D_s h) / M (w = E dx + L du).
  static void reduce_rows(const Eigen::VectorXd& rs, const Eigen::VectorXd& slack_bound,
                          const StageVariable<NX, NU>& vi, const StageKkt<NX, NU>& ai, StageWork& w) {
    if (w.D_soft.size() > 0) {
      w.g_soft = (ai.comp_soft - vi.lam_soft.cwiseProduct(ai.ineq_soft)).cwiseQuotient(vi.t_soft);
      w.gh_soft = (slack_bound.array() > 0.0).select(ai.comp_slack.cwiseQuotient(vi.s), 0.0) + ai.dual_s;  // h
      w.gt_soft = ((rs + w.Dz).cwiseProduct(w.g_soft) - w.Ds.cwiseProduct(w.gh_soft)).cwiseProduct(w.Minv);
      w.gh_soft += w.g_soft;  // g + h
    }
    if (w.D_hard.size() > 0) {
      w.g_hard = (ai.comp_hard - vi.lam_hard.cwiseProduct(ai.ineq_hard)).cwiseQuotient(vi.t_hard);
    }
  }

  // Step 2, recovery of the eliminated quantities from (dx, du) of the stage.
  static void recover_rows(const RowBlock<NX>& E, const RowBlock<NU>* L, const RowBlock<NX>& G, const RowBlock<NU>* H,
                           const Eigen::VectorXd& slack_bound, const StageVariable<NX, NU>& vi,
                           const StageKkt<NX, NU>& ai, StageWork& w, StageVariable<NX, NU>* di) {
    if (w.D_soft.size() > 0) {
      w.w_soft.noalias() = E * di->x;
      if (L != nullptr) w.w_soft.noalias() += (*L) * di->u;
      di->s = (w.Ds.cwiseProduct(w.w_soft) + w.gh_soft).cwiseProduct(w.Minv);
      di->lam_soft = w.D_soft.cwiseProduct(w.w_soft) + w.gt_soft;  // D~ stays bounded as t_soft -> 0
      di->t_soft = ai.ineq_soft - w.w_soft + di->s;
      di->lam_slack = (slack_bound.array() > 0.0)
                          .select((ai.comp_slack - vi.lam_slack.cwiseProduct(di->s)).cwiseQuotient(vi.s), 0.0);
    }
    if (w.D_hard.size() > 0) {
      w.w_hard.noalias() = G * di->x;
      if (H != nullptr) w.w_hard.noalias() += (*H) * di->u;
      di->lam_hard = w.D_hard.cwiseProduct(w.w_hard) + w.g_hard;
      di->t_hard = ai.ineq_hard - w.w_hard;
    }
  }

  // Cholesky of Rbar. Only if it fails or a pivot^2 is <= delta, delta = regularization *
  // max(1, max diag R) (R >= 0 without bounds can make Rbar singular), Rbar += delta I. delta is
  // scaled by the data R, not by Rbar: lam/t of active rows makes Rbar badly scaled near the
  // solution, which its Cholesky factor handles and a regularisation relative to it would spoil.
  bool cholesky(const Mat<NU, NU>& R, Mat<NU, NU>& Rbar, double regularization, StageWork& w) {
    const double delta = regularization * std::max(1.0, R.diagonal().maxCoeff());
    w.llt.compute(Rbar);
    if (w.llt.info() == Eigen::Success && w.llt.matrixLLT().diagonal().array().square().minCoeff() > delta) return true;
    Rbar.diagonal().array() += delta;
    ++regularizations_;
    w.llt.compute(Rbar);
    return w.llt.info() == Eigen::Success;
  }

  std::vector<StageWork> work_;
  int regularizations_ = 0;
};

}  // namespace fg::control::qp
