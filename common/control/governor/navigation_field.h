#pragma once
// The ERG navigation field ρ(v, r) of (23)-(25): attraction to r, bounded linear repulsion from
// obstacles within the influence margin ζ, and circulation around them. Obstacles are any convex
// primitive of the map: C_j(v) is the signed clearance of the vehicle at v to obstacle j and the
// unit gradient of C_j replaces the radial direction (v − o_j)^ of the circular case.
#include "common/control/tuning.h"
#include "common/geometry/obstacle_map.h"

#include <Eigen/Core>

#include <algorithm>
#include <vector>

namespace fg::control {

struct NavigationFieldParts {
  Eigen::Vector3d attraction = Eigen::Vector3d::Zero();   // (24a)
  Eigen::Vector3d repulsion = Eigen::Vector3d::Zero();    // (24b)
  Eigen::Vector3d circulation = Eigen::Vector3d::Zero();  // (24c)
  int worst_obstacle = -1;                                // j* of (25), -1 if none within ζ
  Eigen::Vector3d total() const { return attraction + repulsion + circulation; }  // (23)
};

class NavigationField {
 public:
  explicit NavigationField(const GovernorTuning& tuning)
      : eta_(tuning.nf_smoothing), zeta_(tuning.nf_influence), delta_(tuning.nf_static_margin),
        alpha_(tuning.nf_circulation), worst_case_(tuning.nf_worst_case_obstacle) {}

  // The tangent of obstacle j for circulation: the unit direction orthogonal to the obstacle's
  // gradient n that points the same way as the net attraction + repulsion field (the sign rule of
  // α_oj in the text); in the plane this is ±[n_2, −n_1]ᵀ of (24c). If the net field is parallel to
  // n (a saddle), the counter-clockwise tangent about +z is taken.
  static Eigen::Vector3d circulation_direction(const Eigen::Vector3d& n, const Eigen::Vector3d& net) {
    Eigen::Vector3d t = net - net.dot(n) * n;
    if (t.norm() > 1e-9) return t.normalized();
    t = Eigen::Vector3d::UnitZ().cross(n);
    if (t.norm() < 1e-9) t = Eigen::Vector3d::UnitX().cross(n);
    return t.normalized();
  }

  // ρ(v, r) in world coordinates (positions of the vehicle's reference).
  NavigationFieldParts evaluate(const Eigen::Vector3d& v, const Eigen::Vector3d& r,
                                const geometry::ObstacleMap& map) const {
    NavigationFieldParts parts;
    const Eigen::Vector3d to_target = r - v;
    parts.attraction = to_target / std::max(to_target.norm(), eta_);  // (24a)
    map.within(v, zeta_, nearby_);
    if (nearby_.empty()) return parts;
    // Repulsion weight max((ζ − C_j)/(ζ − δ), 0) of (24b); nearby_ holds only C_j <= ζ.
    auto weight = [&](const geometry::DistanceQuery& q) { return std::max((zeta_ - q.distance) / (zeta_ - delta_), 0.0); };
    if (worst_case_) {
      // (25): only the obstacle with the largest repulsion weight, i.e. the smallest clearance.
      const auto& worst = *std::min_element(nearby_.begin(), nearby_.end(),
                                            [](const auto& a, const auto& b) { return a.distance < b.distance; });
      parts.worst_obstacle = worst.obstacle;
      parts.repulsion = weight(worst) * worst.gradient;
      if (worst.distance < zeta_)  // H(ζ − C_j*) of (24c)
        parts.circulation = alpha_ * circulation_direction(worst.gradient, parts.attraction + parts.repulsion);
      return parts;
    }
    double largest = -1.0;
    for (const auto& q : nearby_) {
      parts.repulsion += weight(q) * q.gradient;  // −w (o_j − v)^ = w ∇C_j (24b)
      if (weight(q) > largest) {
        largest = weight(q);
        parts.worst_obstacle = q.obstacle;
      }
    }
    const Eigen::Vector3d net = parts.attraction + parts.repulsion;
    for (const auto& q : nearby_)
      if (q.distance < zeta_) parts.circulation += alpha_ * circulation_direction(q.gradient, net);  // (24c)
    return parts;
  }

 private:
  double eta_, zeta_, delta_, alpha_;
  bool worst_case_;
  mutable std::vector<geometry::DistanceQuery> nearby_;  // scratch, reused between calls
};

}  // namespace fg::control
