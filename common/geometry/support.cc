#include "common/geometry/support.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace fg::geometry {

Eigen::Vector3d support_point(const ObstacleSpec& spec, const Eigen::Vector3d& direction) {
  if (spec.kind == ShapeKind::kConvexPolytope) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& vertex : spec.vertices) mean += vertex;
    mean /= static_cast<double>(spec.vertices.size());
    if (direction.squaredNorm() == 0.0) return mean;
    const Eigen::Vector3d* best = &spec.vertices.front();
    for (const auto& vertex : spec.vertices)
      if (direction.dot(vertex) > direction.dot(*best)) best = &vertex;
    return *best;
  }
  if (direction.squaredNorm() == 0.0) return spec.center;
  const Eigen::Matrix3d rotation = spec.orientation.normalized().toRotationMatrix();
  const Eigen::Vector3d local = rotation.transpose() * direction;  // the direction in the body frame
  switch (spec.kind) {
    case ShapeKind::kSphere:
      return spec.center + spec.radius * direction.normalized();
    case ShapeKind::kEllipsoid: {
      // max dᵀ(A s) over ‖s‖ <= 1, A = diag(semi-axes): s = A d / ‖A d‖, the point A² d / ‖A d‖.
      const Eigen::Vector3d scaled = spec.extent.cwiseProduct(local);
      return spec.center + rotation * (spec.extent.cwiseProduct(scaled) / scaled.norm());
    }
    case ShapeKind::kBox: {
      Eigen::Vector3d corner;
      // A face or edge orthogonal to the direction: its middle (a planar rectangle's support stays at z = 0).
      for (int i = 0; i < 3; ++i) corner(i) = (local(i) > 0.0 ? 0.5 : local(i) < 0.0 ? -0.5 : 0.0) * spec.extent(i);
      return spec.center + rotation * corner;
    }
    case ShapeKind::kConvexPolytope:
      break;
  }
  return spec.center;
}

double bounding_radius(const ObstacleSpec& spec) {
  const Eigen::Vector3d centre = support_point(spec, Eigen::Vector3d::Zero());
  double radius = 0.0;
  constexpr int kDirections = 32;
  for (int i = 0; i < kDirections; ++i) {
    const double angle = 2.0 * M_PI * i / kDirections;
    radius = std::max(radius, (support_point(spec, {std::cos(angle), std::sin(angle), 0.0}) - centre).norm());
  }
  return radius;
}

double gap_between(const ObstacleMap& map, int a, int b, double tolerance) {
  const double r = map.vehicle_radius();  // the map measures from a ball of this radius
  const Eigen::Vector3d centre_b = support_point(map.spec(b), Eigen::Vector3d::Zero());
  Eigen::Vector3d p = support_point(map.spec(a), centre_b - support_point(map.spec(a), Eigen::Vector3d::Zero()));
  constexpr int kMaxIterations = 200;
  for (int i = 0; i < kMaxIterations; ++i) {
    const DistanceQuery to_b = map.distance(b, p);
    if (to_b.distance + r <= tolerance) return to_b.distance + r;  // p on a is in (or at) b
    const DistanceQuery to_a = map.distance(a, to_b.obstacle_point);
    if (to_a.distance + r <= tolerance) return to_a.distance + r;  // b's point is in (or at) a
    const Eigen::Vector3d next = to_a.obstacle_point;
    if ((next - p).norm() < tolerance) return to_b.distance + r;
    p = next;
  }
  return map.distance(b, p).distance + r;
}

}  // namespace fg::geometry
