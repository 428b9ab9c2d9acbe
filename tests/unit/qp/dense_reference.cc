#include "tests/unit/qp/dense_reference.h"

#include <Eigen/LU>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>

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

}  // namespace

// Infeasible-start primal-dual method with margins w = d - C z >= 0 and multipliers lam >= 0:
//   H z + g + Aeq'y + C'lam = 0,  Aeq z = beq,  C z + w = d,  w .* lam = 0.
DenseResult solve_dense(const DenseQp& qp, double tolerance, int max_iterations) {
  const Eigen::Index n = qp.H.rows();
  const Eigen::Index me = qp.Aeq.rows();
  const Eigen::Index mi = qp.C.rows();
  const auto& C = qp.C;
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(me);
  Eigen::VectorXd w = (qp.d - C * z).cwiseMax(1.0);
  Eigen::VectorXd lam = Eigen::VectorXd::Ones(mi);
  const double scale = 1.0 + std::max({inf_norm(qp.g), inf_norm(qp.beq), inf_norm(qp.d)});

  DenseResult result;
  Eigen::MatrixXd K(n + me, n + me);
  for (int k = 0; k < max_iterations; ++k) {
    const Eigen::VectorXd rd = qp.H * z + qp.g + qp.Aeq.transpose() * y + C.transpose() * lam;
    const Eigen::VectorXd re = qp.Aeq * z - qp.beq;
    const Eigen::VectorXd ri = C * z + w - qp.d;
    const double mu = mi > 0 ? w.dot(lam) / static_cast<double>(mi) : 0.0;
    result.iterations = k;
    if (std::max({inf_norm(rd), inf_norm(re), inf_norm(ri)}) <= tolerance * scale && mu <= tolerance * 1e-2 * scale) {
      result.converged = true;
      break;
    }
    const Eigen::VectorXd D = lam.cwiseQuotient(w);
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
      rhs.head(n) = -rd - C.transpose() * (lam.cwiseProduct(ri) - rc).cwiseQuotient(w);
      rhs.tail(me) = -re;
      const Eigen::VectorXd sol = lu.solve(rhs);
      *dz = sol.head(n);
      *dy = sol.tail(me);
      *dw = -ri - C * (*dz);
      *dl = (-rc - lam.cwiseProduct(*dw)).cwiseQuotient(w);
    };
    Eigen::VectorXd dz, dw, dl, dy;
    newton(w.cwiseProduct(lam), &dz, &dw, &dl, &dy);
    const double a_aff = std::min(max_step(w, dw), max_step(lam, dl));
    const double mu_aff = mi > 0 ? (w + a_aff * dw).dot(lam + a_aff * dl) / static_cast<double>(mi) : 0.0;
    const double sigma = mu > 0.0 ? std::pow(mu_aff / mu, 3) : 0.0;
    const Eigen::VectorXd rc = (w.cwiseProduct(lam) + dw.cwiseProduct(dl)).array() - sigma * mu;
    newton(rc, &dz, &dw, &dl, &dy);
    const double alpha = std::min(1.0, 0.99 * std::min(max_step(w, dw), max_step(lam, dl)));
    z += alpha * dz;
    y += alpha * dy;
    w += alpha * dw;
    lam += alpha * dl;
  }
  result.z = z;
  result.objective = 0.5 * z.dot(qp.H * z) + qp.g.dot(z);
  return result;
}

}  // namespace fg::control::qp::testing
