#include "tests/unit/qp/dense_reference.h"

#include <Eigen/LU>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <vector>

namespace fg::control::qp::testing {
namespace {

double inf_norm(const Eigen::VectorXd& v) { return v.size() > 0 ? v.lpNorm<Eigen::Infinity>() : 0.0; }

double max_step(const Eigen::VectorXd& v, const Eigen::VectorXd& dv) {
  double alpha = 1.0;
  for (Eigen::Index j = 0; j < v.size(); ++j) {
    if (dv(j) < 0.0) alpha = std::min(alpha, -v(j) / dv(j));
  }
  return alpha;
}

// Largest relative violation of the KKT conditions of (z, y, lam):
//   H z + g + Aeq'y + C'lam = 0,  Aeq z = beq,  C z <= d,  lam >= 0,  lam .* (C z - d) = 0.
double kkt_residual(const DenseQp& qp, const Eigen::VectorXd& z, const Eigen::VectorXd& y, const Eigen::VectorXd& lam) {
  const Eigen::VectorXd Hz = qp.H * z;
  const Eigen::VectorXd Aty = qp.Aeq.transpose() * y;
  const Eigen::VectorXd Ctl = qp.C.transpose() * lam;
  const Eigen::VectorXd Az = qp.Aeq * z;
  const Eigen::VectorXd Cz = qp.C * z;
  const Eigen::VectorXd row = Cz - qp.d;
  const double objective = 0.5 * z.dot(Hz) + qp.g.dot(z);
  const double stationarity =
      inf_norm(Hz + qp.g + Aty + Ctl) / (1.0 + std::max({inf_norm(qp.g), inf_norm(Hz), inf_norm(Aty), inf_norm(Ctl)}));
  const double equality = inf_norm(Az - qp.beq) / (1.0 + std::max(inf_norm(qp.beq), inf_norm(Az)));
  const double inequality =
      std::max(0.0, row.size() > 0 ? row.maxCoeff() : 0.0) / (1.0 + std::max(inf_norm(qp.d), inf_norm(Cz)));
  const double sign = std::max(0.0, lam.size() > 0 ? -lam.minCoeff() : 0.0) / (1.0 + inf_norm(lam));
  const double complementarity = inf_norm(lam.cwiseProduct(row)) / (1.0 + std::abs(objective));
  return std::max({stationarity, equality, inequality, sign, complementarity});
}

// Phase 1: infeasible-start primal-dual method with margins w = d - C z >= 0 and multipliers
// lam >= 0 (Mehrotra predictor-corrector on the normal equations of the KKT system):
//   H z + g + Aeq'y + C'lam = 0,  Aeq z = beq,  C z + w = d,  w .* lam = 0.
void interior_point(const DenseQp& qp, double tolerance, int max_iterations, DenseResult* result, Eigen::VectorXd* w) {
  const Eigen::Index n = qp.H.rows();
  const Eigen::Index me = qp.Aeq.rows();
  const Eigen::Index mi = qp.C.rows();
  const auto& C = qp.C;
  Eigen::VectorXd& z = result->z;
  Eigen::VectorXd& y = result->y;
  Eigen::VectorXd& lam = result->lam;
  z = Eigen::VectorXd::Zero(n);
  y = Eigen::VectorXd::Zero(me);
  *w = (qp.d - C * z).cwiseMax(1.0);
  lam = Eigen::VectorXd::Ones(mi);
  const double scale = 1.0 + std::max({inf_norm(qp.g), inf_norm(qp.beq), inf_norm(qp.d)});
  Eigen::MatrixXd K(n + me, n + me);
  for (int k = 0; k < max_iterations; ++k) {
    const Eigen::VectorXd rd = qp.H * z + qp.g + qp.Aeq.transpose() * y + C.transpose() * lam;
    const Eigen::VectorXd re = qp.Aeq * z - qp.beq;
    const Eigen::VectorXd ri = C * z + *w - qp.d;
    const double mu = mi > 0 ? w->dot(lam) / static_cast<double>(mi) : 0.0;
    result->iterations = k;
    if (std::max({inf_norm(rd), inf_norm(re), inf_norm(ri)}) <= tolerance * scale && mu <= tolerance * scale) return;
    const Eigen::VectorXd D = lam.cwiseQuotient(*w);
    K.setZero();
    const Eigen::SparseMatrix<double> DC = D.asDiagonal() * C;
    const Eigen::SparseMatrix<double> CtDC = Eigen::SparseMatrix<double>(C.transpose()) * DC;
    K.topLeftCorner(n, n) = qp.H + Eigen::MatrixXd(CtDC);
    K.topRightCorner(n, me) = qp.Aeq.transpose();
    K.bottomLeftCorner(me, n) = qp.Aeq;
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(K);
    const auto newton = [&](const Eigen::VectorXd& rc, Eigen::VectorXd* dz, Eigen::VectorXd* dw, Eigen::VectorXd* dl,
                            Eigen::VectorXd* dy) {
      Eigen::VectorXd rhs(n + me);
      rhs.head(n) = -rd - C.transpose() * (lam.cwiseProduct(ri) - rc).cwiseQuotient(*w);
      rhs.tail(me) = -re;
      const Eigen::VectorXd sol = lu.solve(rhs);
      *dz = sol.head(n);
      *dy = sol.tail(me);
      *dw = -ri - C * (*dz);
      *dl = (-rc - lam.cwiseProduct(*dw)).cwiseQuotient(*w);
    };
    Eigen::VectorXd dz, dw, dl, dy;
    newton(w->cwiseProduct(lam), &dz, &dw, &dl, &dy);
    const double a_aff = std::min(max_step(*w, dw), max_step(lam, dl));
    const double mu_aff = mi > 0 ? (*w + a_aff * dw).dot(lam + a_aff * dl) / static_cast<double>(mi) : 0.0;
    const double sigma = mu > 0.0 ? std::pow(mu_aff / mu, 3) : 0.0;
    const Eigen::VectorXd rc = (w->cwiseProduct(lam) + dw.cwiseProduct(dl)).array() - sigma * mu;
    newton(rc, &dz, &dw, &dl, &dy);
    const double alpha = std::min(1.0, 0.99 * std::min(max_step(*w, dw), max_step(lam, dl)));
    z += alpha * dz;
    y += alpha * dy;
    *w += alpha * dw;
    lam += alpha * dl;
  }
  result->iterations = max_iterations;
}

// Phase 2: the KKT system of the active rows a,
//   [H Aeq' Ca'; Aeq 0 0; Ca 0 0] (z, y, lam_a) = (-g, beq, d_a),  lam of the other rows = 0,
// solved by LU with two steps of iterative refinement; then drop the active rows with lam < 0 and
// add the violated inactive rows, until neither exists.
void polish(const DenseQp& qp, const Eigen::VectorXd& w, double tolerance, DenseResult* result) {
  const Eigen::Index n = qp.H.rows();
  const Eigen::Index me = qp.Aeq.rows();
  const Eigen::Index mi = qp.C.rows();
  const Eigen::MatrixXd C = Eigen::MatrixXd(qp.C);
  std::vector<bool> active(static_cast<std::size_t>(mi));
  for (Eigen::Index j = 0; j < mi; ++j) active[static_cast<std::size_t>(j)] = result->lam(j) > w(j);
  constexpr int kMaxRounds = 50;
  for (int round = 0; round < kMaxRounds; ++round) {
    std::vector<Eigen::Index> rows;
    for (Eigen::Index j = 0; j < mi; ++j) {
      if (active[static_cast<std::size_t>(j)]) rows.push_back(j);
    }
    const auto ma = static_cast<Eigen::Index>(rows.size());
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + me + ma, n + me + ma);
    Eigen::VectorXd rhs(n + me + ma);
    K.topLeftCorner(n, n) = qp.H;
    K.block(0, n, n, me) = qp.Aeq.transpose();
    K.block(n, 0, me, n) = qp.Aeq;
    rhs.head(n) = -qp.g;
    rhs.segment(n, me) = qp.beq;
    for (Eigen::Index a = 0; a < ma; ++a) {
      const auto j = rows[static_cast<std::size_t>(a)];
      K.block(0, n + me + a, n, 1) = C.row(j).transpose();
      K.block(n + me + a, 0, 1, n) = C.row(j);
      rhs(n + me + a) = qp.d(j);
    }
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(K);
    Eigen::VectorXd sol = lu.solve(rhs);
    for (int refine = 0; refine < 2; ++refine) sol += lu.solve(rhs - K * sol);
    if (!sol.allFinite()) return;
    result->z = sol.head(n);
    result->y = sol.segment(n, me);
    result->lam.setZero(mi);
    for (Eigen::Index a = 0; a < ma; ++a) result->lam(rows[static_cast<std::size_t>(a)]) = sol(n + me + a);
    const Eigen::VectorXd row = C * result->z - qp.d;
    const double lam_tol = tolerance * (1.0 + inf_norm(result->lam));
    const double row_tol = tolerance * (1.0 + std::max(inf_norm(qp.d), inf_norm(C * result->z)));
    int changes = 0;
    for (Eigen::Index j = 0; j < mi; ++j) {
      auto&& in = active[static_cast<std::size_t>(j)];
      if ((in && result->lam(j) < -lam_tol) || (!in && row(j) > row_tol)) {
        in = !in;
        ++changes;
      }
    }
    result->active_set_changes += changes;
    if (changes == 0) return;
  }
}

}  // namespace

DenseResult solve_dense(const DenseQp& qp, double tolerance, int max_iterations) {
  DenseResult result;
  Eigen::VectorXd w;
  // The interior point only has to reveal the active set: 1e-9 is far inside every margin that
  // the random problems keep, and the polish does the rest.
  interior_point(qp, 1e-9, max_iterations, &result, &w);
  polish(qp, w, tolerance, &result);
  result.objective = 0.5 * result.z.dot(qp.H * result.z) + qp.g.dot(result.z);
  result.kkt = kkt_residual(qp, result.z, result.y, result.lam);
  result.converged = result.kkt <= tolerance;
  return result;
}

}  // namespace fg::control::qp::testing
