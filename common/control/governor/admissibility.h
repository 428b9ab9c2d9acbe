#pragma once
// Static admissibility v ∈ V_δ (4): m_y(v) ∈ (1 − δ) Y. Box-constrained outputs (inputs and bounded
// states at the equilibrium) must lie inside their boxes shrunk about the centre by the fraction δ;
// obstacle outputs [0, ∞) must keep a clearance of at least δ_o (the NF's static margin).
#include "common/control/tuning.h"
#include "common/geometry/obstacle_map.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace fg::control {

template <class Model>
class StaticAdmissibility {
 public:
  using Reference = typename Model::Reference;

  StaticAdmissibility(const Model& model, const geometry::ObstacleMap& map, const GovernorTuning& tuning)
      : model_(&model),
        map_(&map),
        box_fraction_(tuning.static_box_margin_fraction),
        obstacle_clearance_(tuning.nf_static_margin) {}

  static bool inside_shrunk_box(double value, double lower, double upper, double fraction) {
    const double centre = 0.5 * (lower + upper);
    const double half = 0.5 * (upper - lower) * (1.0 - fraction);
    return std::abs(value - centre) <= half;
  }

  // (4) for the equilibrium of v.
  bool contains(const Reference& v) const {
    if (!v.allFinite()) return false;
    const auto& plant = model_->continuous();
    const auto u_eq = plant.equilibrium_input(v);
    const auto lo = plant.input_lower();
    const auto hi = plant.input_upper();
    for (int j = 0; j < Model::kInputs; ++j)
      if (!inside_shrunk_box(u_eq(j), lo(j), hi(j), box_fraction_)) return false;
    const auto x_eq = plant.equilibrium_state(v);
    for (const auto& bound : plant.state_bounds())
      if (!inside_shrunk_box(x_eq(bound.index), bound.lower, bound.upper, box_fraction_)) return false;
    return map_->min_distance(plant.reference_position(v)) >= obstacle_clearance_;
  }

  // r* of the control objectives: the closest point of R_δ = m_z(V_δ) (5) to r, by repeated
  // projection onto the worst obstacle's clearance level δ_o along its distance gradient (exact in
  // one step for a single circle; a few steps where inflated obstacles meet). Box outputs do not
  // depend on v for positional references, so only obstacles move it.
  Reference closest_admissible(const Reference& r, int max_iterations = 100) const {
    const auto& plant = model_->continuous();
    const Eigen::Vector3d target = plant.reference_position(r);
    return plant.reference_from_position(project_to_level(target, target, max_iterations));
  }

  // Beyond the paper: r* as a set. Where r sits on a symmetry of the obstacles (the centre of a box
  // or a circle, midway between two), several points of R_δ are equally close to r and the
  // projection above picks one by the accident of a gradient. Here the projection starts from r and
  // from points just off r all round it and toward `toward`; every result within `tie_tolerance` [m]
  // of the closest is kept (duplicates merged), the one nearest to `toward` first: the one a vehicle
  // whose auxiliary reference is at `toward` reaches.
  static constexpr double kTieTolerance = 1e-3;
  std::vector<Reference> closest_admissible_set(const Reference& r, const Reference& toward,
                                                double tie_tolerance = kTieTolerance) const {
    const auto& plant = model_->continuous();
    const Eigen::Vector3d target = plant.reference_position(r);
    const Eigen::Vector3d near = plant.reference_position(toward);
    if (map_->min_distance(target) >= obstacle_clearance_) return {r};
    std::vector<Eigen::Vector3d> starts{target};
    constexpr double kOffset = 1e-4;
    constexpr int kDirections = 16;
    if ((near - target).norm() > 1e-12) starts.push_back(target + kOffset * (near - target).normalized());
    for (int i = 0; i < kDirections; ++i) {
      const double angle = 2.0 * M_PI * i / kDirections;
      starts.push_back(target + kOffset * Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0));
    }
    std::vector<Eigen::Vector3d> found;
    double closest = std::numeric_limits<double>::infinity();
    for (const auto& start : starts) {
      const Eigen::Vector3d p = project_to_level(target, start, 100);
      if (!p.allFinite() || map_->min_distance(p) < obstacle_clearance_) continue;
      found.push_back(p);
      closest = std::min(closest, (p - target).norm());
    }
    if (found.empty()) return {closest_admissible(r)};
    std::vector<Eigen::Vector3d> tied;
    for (const auto& p : found) {
      if ((p - target).norm() > closest + tie_tolerance) continue;
      if (std::none_of(tied.begin(), tied.end(), [&](const Eigen::Vector3d& q) { return (q - p).norm() < 1e-6; }))
        tied.push_back(p);
    }
    std::stable_sort(tied.begin(), tied.end(), [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      return (a - near).norm() < (b - near).norm();
    });
    std::vector<Reference> out;
    for (const auto& p : tied) out.push_back(plant.reference_from_position(p));
    return out;
  }

  double obstacle_clearance() const { return obstacle_clearance_; }

 private:
  // The fixed point of the projection of `target` onto the level C = δ_o, iterated from `start`.
  Eigen::Vector3d project_to_level(const Eigen::Vector3d& target, const Eigen::Vector3d& start,
                                   int max_iterations) const {
    Eigen::Vector3d p = start;
    for (int it = 0; it < max_iterations; ++it) {
      const auto nearest = map_->nearest(p);
      if (nearest.obstacle < 0 || (it == 0 && nearest.distance >= obstacle_clearance_)) break;  // p ∈ R_δ
      // Projection of r onto the tangent plane of the level C = δ_o at p: drops the part of p − r
      // along the level set (the optimality condition of min ‖p − r‖ s.t. C(p) = δ_o), and a Newton
      // step onto the level. Penetration gradients of the signed path are approximate; the
      // separated queries that finish the iteration are exact.
      const Eigen::Vector3d& n = nearest.gradient;
      const double gap = obstacle_clearance_ - nearest.distance;
      const Eigen::Vector3d next = target + (p - target).dot(n) * n + gap * n;
      const bool converged = gap <= 0.0 && gap > -1e-10 && (next - p).norm() < 1e-10;
      p = next;
      if (converged) break;
    }
    for (int it = 0; it < 10 && map_->min_distance(p) < obstacle_clearance_; ++it)  // end on the admissible side
      p += 1e-12 * (1 << it) * map_->nearest(p).gradient;
    return p;
  }

  const Model* model_;
  const geometry::ObstacleMap* map_;
  double box_fraction_;
  double obstacle_clearance_;
};

}  // namespace fg::control
