#include "common/geometry/support.h"

#include <Eigen/Geometry>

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
      for (int i = 0; i < 3; ++i) corner(i) = (local(i) >= 0.0 ? 0.5 : -0.5) * spec.extent(i);
      return spec.center + rotation * corner;
    }
    case ShapeKind::kConvexPolytope: break;
  }
  return spec.center;
}

}  // namespace fg::geometry
