#pragma once
// Residual of the homogeneous embedding of the QP, and the same layout as the right-hand side of
// the Newton system.
//
// With z = (x, u, s) and the constraints written as F z + f tau = 0 (x_0 = x0 and (32c)) and
// C z + b tau + t = 0 (bounds, soft rows, hard rows), the embedding is (Clarabel's for QPs):
//   dual    : P z + q tau + F'y + C'lam                    = 0
//   eq      : F z + f tau                                  = 0
//   ineq    : C z + b tau + t                              = 0
//   gap     : z'P z / tau + q'z - f'y - b'lam + kappa      = 0
//   comp    : t .* lam = 0, s .* lam_slack = 0, tau kappa = 0,  t, lam, s, lam_slack, tau, kappa >= 0.
// At tau > 0 this is the KKT system of the QP scaled by tau; tau -> 0 with kappa > 0 gives a
// certificate of infeasibility (b'lam + f'y > 0) or of unboundedness (q'z < 0).
#include "common/control/qp/qp_masks.h"
#include "common/control/qp/qp_problem.h"
#include "common/control/qp/qp_types.h"
#include "common/control/qp/qp_variable.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <vector>

namespace fg::control::qp {

template <int NX, int NU>
struct StageKkt {
  Vec<NX> dual_x = Vec<NX>::Zero();
  Vec<NU> dual_u = Vec<NU>::Zero();  // stage N: unused, stays 0
  Eigen::VectorXd dual_s;            // slack stationarity rs .* s + sigma tau - lam_soft - lam_slack
  Vec<NX> eq = Vec<NX>::Zero();      // row that defines x_i: x0 tau - x_0, or A x + B u + d tau - x_i
  Eigen::VectorXd ineq_soft, ineq_hard;
  Vec<NU> ineq_lb = Vec<NU>::Zero(), ineq_ub = Vec<NU>::Zero();
  Eigen::VectorXd comp_soft, comp_slack, comp_hard;
  Vec<NU> comp_lb = Vec<NU>::Zero(), comp_ub = Vec<NU>::Zero();

  StageKkt(int soft_rows, int hard_rows)
      : dual_s(Eigen::VectorXd::Zero(soft_rows)),
        ineq_soft(Eigen::VectorXd::Zero(soft_rows)),
        ineq_hard(Eigen::VectorXd::Zero(hard_rows)),
        comp_soft(Eigen::VectorXd::Zero(soft_rows)),
        comp_slack(Eigen::VectorXd::Zero(soft_rows)),
        comp_hard(Eigen::VectorXd::Zero(hard_rows)) {}
};

// One vector in the row space of the Newton system (residuals or right-hand sides).
template <int NX, int NU>
struct KktVector {
  std::vector<StageKkt<NX, NU>> stages;  // 0..N
  double gap = 0.0;                      // tau row
  double comp_tau = 0.0;                 // tau * kappa

  explicit KktVector(const Dimensions& dims) {
    stages.reserve(dims.soft_rows.size());
    for (std::size_t i = 0; i < dims.soft_rows.size(); ++i) stages.emplace_back(dims.soft_rows[i], dims.hard_rows[i]);
  }
};

// Norms and inner products gathered while evaluating the residual (infinity norms).
struct ResidualSummary {
  double dual = 0.0, eq = 0.0, ineq = 0.0;  // residual norms
  double comp = 0.0;                        // sum of t lam, tau kappa included
  double natural = 0.0;                     // max min(t, lam) over the pairs that exist (natural residual)
  double Pz = 0.0;                          // ||P z||
  double FtyCtl = 0.0;                      // ||F'y + C'lam|| (the Farkas certificate residual)
  double Fz = 0.0;                          // ||F z||
  double Fz_terms = 0.0;                    // max(||A x||, ||B u||, ||x||): scale of the equality rows
  double Cz = 0.0;                          // ||C z||
  double Cz_plus = 0.0;                     // ||max(C z, 0)||
  double t = 0.0;                           // ||t||
  double zPz = 0.0, qz = 0.0, fy = 0.0, blam = 0.0;
};

template <int NX, int NU>
class Residual {
 public:
  KktVector<NX, NU> r;
  // P z per stage (its s part in Pz_s): needed by the tau row of the Newton step.
  std::vector<Vec<NX>> Pz_x;
  std::vector<Vec<NU>> Pz_u;
  std::vector<Eigen::VectorXd> Pz_s;
  ResidualSummary sum;
  // Data norms (set by prepare): ||(q, r, sigma)||, ||(x0, d)||, ||(c, h, finite lb, ub)||.
  double norm_q = 0.0, norm_f = 0.0, norm_b = 0.0;

  explicit Residual(const Dimensions& dims) : r(dims), Pz_x(dims.soft_rows.size()), Pz_u(dims.soft_rows.size()) {
    for (int rows : dims.soft_rows) Pz_s.emplace_back(Eigen::VectorXd::Zero(rows));
  }

  void prepare(const Problem<NX, NU>& p, const Masks<NX, NU>& masks) {
    norm_q = p.terminal.q.template lpNorm<Eigen::Infinity>();
    norm_f = p.x0.template lpNorm<Eigen::Infinity>();
    norm_b = std::max(inf_norm(p.terminal.c), inf_norm(p.terminal.h));
    for (std::size_t i = 0; i < p.stages.size(); ++i) {
      const auto& st = p.stages[i];
      norm_q = std::max({norm_q, st.q.template lpNorm<Eigen::Infinity>(), st.r.template lpNorm<Eigen::Infinity>(),
                         inf_norm(st.sigma)});
      norm_f = std::max(norm_f, st.d.template lpNorm<Eigen::Infinity>());
      norm_b = std::max({norm_b, inf_norm(st.c), inf_norm(st.h), masks.stages[i].lb.template lpNorm<Eigen::Infinity>(),
                         masks.stages[i].ub.template lpNorm<Eigen::Infinity>()});
    }
    norm_q = std::max(norm_q, inf_norm(p.terminal.sigma));
  }

  // Residual of the embedding at v (the equations of the header comment).
  void evaluate(const Problem<NX, NU>& p, const Masks<NX, NU>& masks, const Variable<NX, NU>& v) {
    rows(p, masks, v);
    r.gap = sum.zPz / v.tau + sum.qz - sum.fy - sum.blam + v.kappa;
    r.comp_tau = v.tau * v.kappa;
    sum.comp += r.comp_tau;
  }

  // Relative residuals of the QP's point v / tau (what Settings::tolerance is compared with).
  Residuals relative(double tau) const {
    Residuals out;
    out.stationarity = sum.dual / tau / (1.0 + std::max({norm_q, sum.Pz / tau, sum.FtyCtl / tau}));
    out.dynamics = sum.eq / tau / (1.0 + std::max(norm_f, sum.Fz_terms / tau));
    out.inequality = sum.ineq / tau / (1.0 + std::max({norm_b, sum.Cz / tau, sum.t / tau}));
    out.complementarity = std::max((sum.comp - r.comp_tau) / (tau * tau) / std::max(1.0, std::abs(objective(tau))),
                                   sum.natural / tau / (1.0 + std::max(norm_b, norm_q)));
    return out;
  }
  Residuals absolute(double tau) const {
    Residuals out;
    out.stationarity = sum.dual / tau;
    out.dynamics = sum.eq / tau;
    out.inequality = sum.ineq / tau;
    out.complementarity = std::max((sum.comp - r.comp_tau) / (tau * tau), sum.natural / tau);
    return out;
  }
  // QP cost at v / tau.
  double objective(double tau) const { return (0.5 * sum.zPz / tau + sum.qz) / tau; }

  // Farkas test: (y, lam) / (f'y + b'lam) satisfies ||F'y + C'lam|| <= eps.
  bool primal_infeasible(double eps) const {
    const double gamma = sum.fy + sum.blam;
    return gamma > 0.0 && sum.FtyCtl <= eps * gamma;
  }
  // Ray test: z / (-q'z) satisfies ||P z||, ||F z||, ||max(C z, 0)|| <= eps.
  bool dual_infeasible(double eps) const {
    const double delta = -sum.qz;
    return delta > 0.0 && std::max({sum.Pz, sum.Fz, sum.Cz_plus}) <= eps * delta;
  }

 private:
  // Every row but the gap, with the norms and inner products of `sum`.
  void rows(const Problem<NX, NU>& p, const Masks<NX, NU>& masks, const Variable<NX, NU>& v) {
    sum = ResidualSummary{};
    const double tau = v.tau;
    const int n = p.horizon();
    // eq row 0: x0 tau - x_0 (32b).
    {
      auto& eq = r.stages[0].eq;
      eq = p.x0 * tau - v.stages[0].x;
      note(sum.eq, eq);
      note(sum.Fz, v.stages[0].x);
      note(sum.Fz_terms, v.stages[0].x);
      sum.fy += p.x0.dot(v.stages[0].y);
    }
    for (int i = 0; i < n; ++i) {
      const auto& st = p.stages[static_cast<std::size_t>(i)];
      const auto& b = masks.stages[static_cast<std::size_t>(i)];
      const auto& vi = v.stages[static_cast<std::size_t>(i)];
      const auto& vn = v.stages[static_cast<std::size_t>(i) + 1];
      auto& ri = r.stages[static_cast<std::size_t>(i)];
      auto& pzx = Pz_x[static_cast<std::size_t>(i)];
      auto& pzu = Pz_u[static_cast<std::size_t>(i)];
      auto& pzs = Pz_s[static_cast<std::size_t>(i)];
      // dual rows: P z + q tau + F'y + C'lam.
      pzx.noalias() = st.Q * vi.x;
      pzx.noalias() += st.S.transpose() * vi.u;
      pzu.noalias() = st.S * vi.x;
      pzu.noalias() += st.R * vi.u;
      pzs = st.rs.cwiseProduct(vi.s);
      Vec<NX> atx = st.A.transpose() * vn.y - vi.y;
      Vec<NU> atu = st.B.transpose() * vn.y + b.has_ub.cwiseProduct(vi.lam_ub) - b.has_lb.cwiseProduct(vi.lam_lb);
      add_rows_transposed(st.E, vi.lam_soft, atx);
      add_rows_transposed(st.G, vi.lam_hard, atx);
      if (b.soft_on_u) add_rows_transposed(st.L, vi.lam_soft, atu);
      if (b.hard_on_u) add_rows_transposed(st.H, vi.lam_hard, atu);
      ri.dual_x = pzx + st.q * tau + atx;
      ri.dual_u = pzu + st.r * tau + atu;
      ri.dual_s = pzs + st.sigma * tau - vi.lam_soft - vi.lam_slack;
      note(sum.dual, ri.dual_x);
      note(sum.dual, ri.dual_u);
      note(sum.dual, ri.dual_s);
      note(sum.Pz, pzx);
      note(sum.Pz, pzu);
      note(sum.Pz, pzs);
      note(sum.FtyCtl, atx);
      note(sum.FtyCtl, atu);
      note_sum(sum.FtyCtl, vi.lam_soft, vi.lam_slack);
      sum.zPz += vi.x.dot(pzx) + vi.u.dot(pzu) + vi.s.dot(pzs);
      sum.qz += st.q.dot(vi.x) + st.r.dot(vi.u) + st.sigma.dot(vi.s);
      // eq row i+1: A x + B u + d tau - x_{i+1} (32c).
      {
        const Vec<NX> ax = st.A * vi.x;
        const Vec<NX> bu = st.B * vi.u;
        const Vec<NX> fz = ax + bu - vn.x;
        auto& eq = r.stages[static_cast<std::size_t>(i) + 1].eq;
        eq = fz + st.d * tau;
        note(sum.eq, eq);
        note(sum.Fz, fz);
        note(sum.Fz_terms, ax);
        note(sum.Fz_terms, bu);
        note(sum.Fz_terms, vn.x);
        sum.fy += st.d.dot(vn.y);
      }
      // ineq rows: C z + b tau + t.
      soft_rows(st.E, b.soft_on_u ? &st.L : nullptr, st.c, b.slack_bound, vi, tau, ri);
      hard_rows(st.G, b.hard_on_u ? &st.H : nullptr, st.h, vi, tau, ri);
      const Vec<NU> lb_row = b.has_lb.cwiseProduct(-vi.u);
      const Vec<NU> ub_row = b.has_ub.cwiseProduct(vi.u);
      ri.ineq_lb = lb_row + b.lb * tau + b.has_lb.cwiseProduct(vi.t_lb);
      ri.ineq_ub = ub_row - b.ub * tau + b.has_ub.cwiseProduct(vi.t_ub);
      note(sum.ineq, ri.ineq_lb);
      note(sum.ineq, ri.ineq_ub);
      note(sum.Cz, lb_row);
      note(sum.Cz, ub_row);
      sum.Cz_plus = std::max({sum.Cz_plus, lb_row.maxCoeff(), ub_row.maxCoeff()});
      note(sum.t, b.has_lb.cwiseProduct(vi.t_lb));
      note(sum.t, b.has_ub.cwiseProduct(vi.t_ub));
      sum.blam += b.lb.dot(vi.lam_lb) - b.ub.dot(vi.lam_ub);
      // comp rows.
      ri.comp_lb = vi.t_lb.cwiseProduct(vi.lam_lb);
      ri.comp_ub = vi.t_ub.cwiseProduct(vi.lam_ub);
      sum.comp += ri.comp_lb.sum() + ri.comp_ub.sum();
      note_natural(vi.t_lb, vi.lam_lb, b.has_lb);
      note_natural(vi.t_ub, vi.lam_ub, b.has_ub);
    }
    {
      const auto& tn = p.terminal;
      const auto& vn = v.stages[static_cast<std::size_t>(n)];
      auto& rn = r.stages[static_cast<std::size_t>(n)];
      auto& pzx = Pz_x[static_cast<std::size_t>(n)];
      auto& pzs = Pz_s[static_cast<std::size_t>(n)];
      pzx.noalias() = tn.Q * vn.x;
      pzs = tn.rs.cwiseProduct(vn.s);
      Vec<NX> atx = -vn.y;
      add_rows_transposed(tn.E, vn.lam_soft, atx);
      add_rows_transposed(tn.G, vn.lam_hard, atx);
      rn.dual_x = pzx + tn.q * tau + atx;
      rn.dual_s = pzs + tn.sigma * tau - vn.lam_soft - vn.lam_slack;
      note(sum.dual, rn.dual_x);
      note(sum.dual, rn.dual_s);
      note(sum.Pz, pzx);
      note(sum.Pz, pzs);
      note(sum.FtyCtl, atx);
      note_sum(sum.FtyCtl, vn.lam_soft, vn.lam_slack);
      sum.zPz += vn.x.dot(pzx) + vn.s.dot(pzs);
      sum.qz += tn.q.dot(vn.x) + tn.sigma.dot(vn.s);
      soft_rows(tn.E, nullptr, tn.c, masks.stages[static_cast<std::size_t>(n)].slack_bound, vn, tau, rn);
      hard_rows(tn.G, nullptr, tn.h, vn, tau, rn);
    }
  }

  template <typename V>
  static void note(double& norm, const V& v) {
    if (v.size() > 0) norm = std::max(norm, v.template lpNorm<Eigen::Infinity>());
  }
  static void note_sum(double& norm, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    if (a.size() > 0) norm = std::max(norm, (a + b).template lpNorm<Eigen::Infinity>());
  }
  // Natural residual of complementarity, min(t, lam) = 0 <=> t >= 0, lam >= 0, t lam = 0 (both are
  // >= 0 here): unlike t lam it bounds the distance to the solution linearly, also for a row whose
  // multiplier is small at the solution (a soft row with a quadratic slack cost at row ~ 0).
  template <typename V>
  void note_natural(const V& t, const V& lam) {
    if (t.size() > 0) sum.natural = std::max(sum.natural, t.cwiseMin(lam).maxCoeff());
  }
  template <typename V>
  void note_natural(const V& t, const V& lam, const V& exists) {
    if (t.size() > 0) sum.natural = std::max(sum.natural, t.cwiseMin(lam).cwiseProduct(exists).maxCoeff());
  }
  static double inf_norm(const Eigen::VectorXd& v) { return v.size() > 0 ? v.template lpNorm<Eigen::Infinity>() : 0.0; }
  template <typename M, typename V>
  static void add_rows_transposed(const M& rows, const Eigen::VectorXd& lam, V& out) {
    if (rows.rows() > 0) out.noalias() += rows.transpose() * lam;
  }

  // Soft rows: E x + L u - s + c tau + t_soft; comp t_soft .* lam_soft and s .* lam_slack.
  void soft_rows(const RowBlock<NX>& E, const RowBlock<NU>* L, const Eigen::VectorXd& c,
                 const Eigen::VectorXd& slack_bound, const StageVariable<NX, NU>& vi, double tau,
                 StageKkt<NX, NU>& ri) {
    if (c.size() == 0) return;
    auto& row = ri.ineq_soft;
    row.noalias() = E * vi.x;
    if (L != nullptr) row.noalias() += (*L) * vi.u;
    row -= vi.s;
    note(sum.Cz, row);
    sum.Cz_plus = std::max(sum.Cz_plus, row.maxCoeff());
    row += c * tau + vi.t_soft;
    note(sum.ineq, row);
    note(sum.t, vi.t_soft);
    note(sum.t, vi.s);
    sum.blam += c.dot(vi.lam_soft);
    ri.comp_soft = vi.t_soft.cwiseProduct(vi.lam_soft);
    ri.comp_slack = vi.s.cwiseProduct(vi.lam_slack);
    sum.comp += ri.comp_soft.sum() + ri.comp_slack.sum();
    note_natural(vi.t_soft, vi.lam_soft);
    note_natural(vi.s, vi.lam_slack, slack_bound);
  }
  // Hard rows: G x + H u + h tau + t_hard; comp t_hard .* lam_hard.
  void hard_rows(const RowBlock<NX>& G, const RowBlock<NU>* H, const Eigen::VectorXd& h,
                 const StageVariable<NX, NU>& vi, double tau, StageKkt<NX, NU>& ri) {
    if (h.size() == 0) return;
    auto& row = ri.ineq_hard;
    row.noalias() = G * vi.x;
    if (H != nullptr) row.noalias() += (*H) * vi.u;
    note(sum.Cz, row);
    sum.Cz_plus = std::max(sum.Cz_plus, row.maxCoeff());
    row += h * tau + vi.t_hard;
    note(sum.ineq, row);
    note(sum.t, vi.t_hard);
    sum.blam += h.dot(vi.lam_hard);
    ri.comp_hard = vi.t_hard.cwiseProduct(vi.lam_hard);
    sum.comp += ri.comp_hard.sum();
    note_natural(vi.t_hard, vi.lam_hard);
  }
};

}  // namespace fg::control::qp
