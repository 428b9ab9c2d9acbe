#pragma once
// Iterate of the homogeneous interior-point method (also used for Newton directions).
//
// The homogeneous self-dual embedding scales every primal and dual quantity by tau > 0, with
// kappa >= 0 its complementary variable: the QP's point is (x, u, s, y, lambda) / tau.
// Every inequality has a margin t >= 0 (t = -(row value)) and a multiplier lam >= 0; the slack of a
// soft row is its own margin for s >= 0, paired with lam_slack.
#include "common/control/qp/qp_masks.h"
#include "common/control/qp/qp_problem.h"

#include <Eigen/Core>

#include <algorithm>
#include <limits>
#include <vector>

namespace fg::control::qp {

template <int NX, int NU>
struct StageVariable {
  Vec<NX> x = Vec<NX>::Zero();
  Vec<NU> u = Vec<NU>::Zero();  // stage N: unused, stays 0
  Vec<NX> y = Vec<NX>::Zero();  // multiplier of the equality that defines x_i
  Eigen::VectorXd s, lam_soft, t_soft, lam_slack;
  Eigen::VectorXd lam_hard, t_hard;
  Vec<NU> lam_lb = Vec<NU>::Zero(), t_lb = Vec<NU>::Ones();  // infinite bound: (1, 0) for good
  Vec<NU> lam_ub = Vec<NU>::Zero(), t_ub = Vec<NU>::Ones();

  StageVariable(int soft_rows, int hard_rows)
      : s(Eigen::VectorXd::Zero(soft_rows)),
        lam_soft(Eigen::VectorXd::Zero(soft_rows)),
        t_soft(Eigen::VectorXd::Zero(soft_rows)),
        lam_slack(Eigen::VectorXd::Zero(soft_rows)),
        lam_hard(Eigen::VectorXd::Zero(hard_rows)),
        t_hard(Eigen::VectorXd::Zero(hard_rows)) {}
};

template <int NX, int NU>
class Variable {
 public:
  std::vector<StageVariable<NX, NU>> stages;  // 0..N
  double tau = 1.0;
  double kappa = 1.0;

  explicit Variable(const Dimensions& dims) {
    stages.reserve(dims.soft_rows.size());
    for (std::size_t i = 0; i < dims.soft_rows.size(); ++i) stages.emplace_back(dims.soft_rows[i], dims.hard_rows[i]);
  }

  // this = a + beta * b (all components).
  void assign_sum(const Variable& a, double beta, const Variable& b) {
    for (std::size_t i = 0; i < stages.size(); ++i) {
      auto& v = stages[i];
      const auto& p = a.stages[i];
      const auto& q = b.stages[i];
      v.x = p.x + beta * q.x;
      v.u = p.u + beta * q.u;
      v.y = p.y + beta * q.y;
      v.s = p.s + beta * q.s;
      v.lam_soft = p.lam_soft + beta * q.lam_soft;
      v.t_soft = p.t_soft + beta * q.t_soft;
      v.lam_slack = p.lam_slack + beta * q.lam_slack;
      v.lam_hard = p.lam_hard + beta * q.lam_hard;
      v.t_hard = p.t_hard + beta * q.t_hard;
      v.lam_lb = p.lam_lb + beta * q.lam_lb;
      v.t_lb = p.t_lb + beta * q.t_lb;
      v.lam_ub = p.lam_ub + beta * q.lam_ub;
      v.t_ub = p.t_ub + beta * q.t_ub;
    }
    tau = a.tau + beta * b.tau;
    kappa = a.kappa + beta * b.kappa;
  }

  // this += alpha * d (the step of the method).
  void axpy(double alpha, const Variable& d) { assign_sum(*this, alpha, d); }

  // Largest alpha such that every nonnegative component stays >= 0 along d (ratio test);
  // +inf if no component decreases. Slacks without s >= 0 (masks) are free.
  double max_step(const Variable& d, const Masks<NX, NU>& masks) const {
    double alpha = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < stages.size(); ++i) {
      const auto& v = stages[i];
      const auto& w = d.stages[i];
      const auto& bound = masks.stages[i].slack_bound;
      for (Eigen::Index j = 0; j < v.s.size(); ++j) {
        if (bound(j) > 0.0 && w.s(j) < 0.0) alpha = std::min(alpha, -v.s(j) / w.s(j));
      }
      alpha = std::min(alpha, ratio(v.lam_slack, w.lam_slack));
      alpha = std::min(alpha, ratio(v.t_soft, w.t_soft));
      alpha = std::min(alpha, ratio(v.lam_soft, w.lam_soft));
      alpha = std::min(alpha, ratio(v.t_hard, w.t_hard));
      alpha = std::min(alpha, ratio(v.lam_hard, w.lam_hard));
      alpha = std::min(alpha, ratio(v.t_lb, w.t_lb));
      alpha = std::min(alpha, ratio(v.lam_lb, w.lam_lb));
      alpha = std::min(alpha, ratio(v.t_ub, w.t_ub));
      alpha = std::min(alpha, ratio(v.lam_ub, w.lam_ub));
    }
    if (d.tau < 0.0) alpha = std::min(alpha, -tau / d.tau);
    if (d.kappa < 0.0) alpha = std::min(alpha, -kappa / d.kappa);
    return alpha;
  }

  // sum of margin * multiplier over all pairs, tau * kappa included, at this + alpha * d.
  // (Dormant bound pairs contribute 1 * 0 and have zero directions.)
  double complementarity(double alpha, const Variable& d) const {
    double sum = (tau + alpha * d.tau) * (kappa + alpha * d.kappa);
    for (std::size_t i = 0; i < stages.size(); ++i) {
      const auto& v = stages[i];
      const auto& w = d.stages[i];
      sum += pair(v.s, w.s, v.lam_slack, w.lam_slack, alpha);
      sum += pair(v.t_soft, w.t_soft, v.lam_soft, w.lam_soft, alpha);
      sum += pair(v.t_hard, w.t_hard, v.lam_hard, w.lam_hard, alpha);
      sum += ((v.t_lb + alpha * w.t_lb).array() * (v.lam_lb + alpha * w.lam_lb).array()).sum();
      sum += ((v.t_ub + alpha * w.t_ub).array() * (v.lam_ub + alpha * w.lam_ub).array()).sum();
    }
    return sum;
  }

  // sum of margin * multiplier at this point.
  double complementarity() const {
    double sum = tau * kappa;
    for (const auto& v : stages) {
      sum += v.s.dot(v.lam_slack) + v.t_soft.dot(v.lam_soft) + v.t_hard.dot(v.lam_hard) + v.t_lb.dot(v.lam_lb) +
             v.t_ub.dot(v.lam_ub);
    }
    return sum;
  }

 private:
  template <typename V>
  static double ratio(const V& v, const V& dv) {
    double alpha = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < v.size(); ++j) {
      if (dv(j) < 0.0) alpha = std::min(alpha, -v(j) / dv(j));
    }
    return alpha;
  }
  static double pair(const Eigen::VectorXd& t, const Eigen::VectorXd& dt, const Eigen::VectorXd& l,
                     const Eigen::VectorXd& dl, double alpha) {
    return ((t + alpha * dt).array() * (l + alpha * dl).array()).sum();
  }
};

}  // namespace fg::control::qp
