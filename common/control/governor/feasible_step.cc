#include "common/control/governor/feasible_step.h"

#include <Eigen/Dense>

#include <algorithm>
#include <limits>

namespace fg::control {
namespace {

// Slack kept inside each linearised boundary, so that rounding leaves the candidate on V_δ's side.
constexpr double kInsideSlack = 1e-9;
constexpr double kFeasibilityTolerance = 1e-12;

}  // namespace

FeasibleStep FeasibleStepProjection::project(const Eigen::Vector3d& v, const Eigen::Vector3d& desired,
                                             const geometry::ObstacleMap& map) const {
  FeasibleStep out;
  out.step = desired;
  const double nearest = map.size() > 0 ? map.min_distance(v) : std::numeric_limits<double>::infinity();
  // Any obstacle the step may reach: the step asked for, plus the way back to the level from inside.
  const double reach = level_ + desired.norm() + std::max(level_ - nearest, 0.0) + 1e-3;
  map.within(v, reach, nearby_);
  if (nearby_.size() > static_cast<std::size_t>(kMaxConstraints)) nearby_.resize(kMaxConstraints);
  const int m = static_cast<int>(nearby_.size());
  // Constraints a_jᵀ d >= b_j.
  Eigen::Matrix<double, Eigen::Dynamic, 3> a(m, 3);
  Eigen::VectorXd b(m);
  for (int j = 0; j < m; ++j) {
    a.row(j) = nearby_[static_cast<std::size_t>(j)].gradient.transpose();
    b(j) = level_ - nearby_[static_cast<std::size_t>(j)].distance + kInsideSlack;
  }
  auto feasible = [&](const Eigen::Vector3d& d) {
    return m == 0 || ((a * d - b).array() >= -kFeasibilityTolerance).all();
  };
  if (feasible(desired)) {
    out.feasible = true;
    return out;
  }
  // A strictly convex QP in three variables: its solution is d = desired + A_Sᵀ λ for the active set S
  // (at most three independent normals) with λ >= 0 and every constraint met. Enumerate S.
  double best = std::numeric_limits<double>::infinity();
  std::vector<int> set;
  auto try_set = [&]() {
    const int s = static_cast<int>(set.size());
    Eigen::Matrix<double, Eigen::Dynamic, 3> as(s, 3);
    Eigen::VectorXd bs(s);
    for (int i = 0; i < s; ++i) {
      as.row(i) = a.row(set[static_cast<std::size_t>(i)]);
      bs(i) = b(set[static_cast<std::size_t>(i)]);
    }
    const Eigen::MatrixXd gram = as * as.transpose();
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(gram);
    if (lu.rank() < s) return;  // dependent normals: a smaller set covers it
    const Eigen::VectorXd lambda = lu.solve(bs - as * desired);
    if ((lambda.array() < 0.0).any()) return;
    const Eigen::Vector3d d = desired + as.transpose() * lambda;
    if (!feasible(d)) return;
    const double distance = (d - desired).squaredNorm();
    if (distance < best) {
      best = distance;
      out.step = d;
      out.feasible = true;
    }
  };
  for (int i = 0; i < m; ++i) {
    set = {i};
    try_set();
    for (int j = i + 1; j < m; ++j) {
      set = {i, j};
      try_set();
      for (int k = j + 1; k < m; ++k) {
        set = {i, j, k};
        try_set();
      }
    }
  }
  if (!out.feasible) out.step = desired;
  return out;
}

}  // namespace fg::control
