#pragma once
// Beyond the paper: the step of Algorithm 1's line 14 projected onto the directions that keep v in the
// obstacle part of V_δ (4), for every obstacle within reach, not only the field's worst one j*. On a
// face or in a corner between obstacles the projected step slides along the boundary where the
// paper's step points into it and every guess of lines 12-18 fails; from a v(k−1) outside V_δ (a map
// update) it leads back in. The signed distance to a convex obstacle is convex, so its linearisation
// at v is a lower bound: a step that keeps every linearised clearance keeps the clearance itself.
// The candidate still goes through lines 15-19 and 23 as every other.
#include "common/geometry/obstacle_map.h"

#include <Eigen/Core>

#include <vector>

namespace fg::control {

struct FeasibleStep {
  Eigen::Vector3d step = Eigen::Vector3d::Zero();
  bool feasible = false;  // false: no step meets them all (then `step` is the one asked for)
};

class FeasibleStepProjection {
 public:
  // `level`: the clearance V_δ asks of the vehicle (the NF's static margin δ_o).
  explicit FeasibleStepProjection(double level) : level_(level) {}

  // argmin ‖d − desired‖ s.t. C_j(v) + ∇C_j(v)·d >= level for the obstacles within reach of v + d.
  FeasibleStep project(const Eigen::Vector3d& v, const Eigen::Vector3d& desired,
                       const geometry::ObstacleMap& map) const;

 private:
  static constexpr int kMaxConstraints = 8;  // nearest obstacles kept; active sets are enumerated
  double level_;
  mutable std::vector<geometry::DistanceQuery> nearby_;  // scratch
};

}  // namespace fg::control
