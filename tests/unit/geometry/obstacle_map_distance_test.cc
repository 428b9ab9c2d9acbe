// Signed distance, gradient and nearest point of each primitive against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "common/geometry/obstacle_map.h"

namespace fg::geometry {
namespace {

constexpr double kR = 0.375;  // R_UAV
constexpr double kPi = 3.14159265358979323846;

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using SignedDistance2d = std::function<double(const Vec2&)>;  // of a point to the 2D primitive

Vec3 in_plane(const Vec2& p) { return {p.x(), p.y(), 0.0}; }

Vec2 to_local(const Vec2& p, const Vec2& center, double angle) { return Eigen::Rotation2Dd(-angle) * (p - center); }

double circle_sd(const Vec2& p, const Vec2& c, double r) { return (p - c).norm() - r; }

double rectangle_sd(const Vec2& p, const Vec2& c, const Vec2& size, double angle) {
  const Vec2 q = to_local(p, c, angle).cwiseAbs() - 0.5 * size;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

// Exact: distance to the nearest edge, negative inside (vertices counter-clockwise).
double polygon_sd(const Vec2& p, const std::vector<Vec2>& v) {
  double nearest = 1e300;
  bool inside = true;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vec2 a = v[i], edge = v[(i + 1) % v.size()] - a;
    const double t = std::clamp((p - a).dot(edge) / edge.squaredNorm(), 0.0, 1.0);
    nearest = std::min(nearest, (p - (a + t * edge)).norm());
    if (edge.x() * (p - a).y() - edge.y() * (p - a).x() < 0.0) inside = false;
  }
  return inside ? -nearest : nearest;
}

// Dense sampling of the boundary, then a ternary search around the best sample; negative inside.
double ellipse_sd(const Vec2& p, const Vec2& c, const Vec2& ab, double angle) {
  const Vec2 q = to_local(p, c, angle);
  const auto distance_at = [&](double t) { return (q - Vec2(ab.x() * std::cos(t), ab.y() * std::sin(t))).norm(); };
  const int samples = 20000;
  const double spacing = 2.0 * kPi / samples;
  double best = 0.0;
  for (int k = 1; k < samples; ++k)
    if (distance_at(k * spacing) < distance_at(best)) best = k * spacing;
  double lo = best - spacing, hi = best + spacing;
  for (int k = 0; k < 100; ++k) {
    const double m1 = lo + (hi - lo) / 3.0, m2 = hi - (hi - lo) / 3.0;
    if (distance_at(m1) < distance_at(m2)) hi = m2;
    else lo = m1;
  }
  const bool inside = (q.cwiseQuotient(ab)).squaredNorm() < 1.0;
  return inside ? -distance_at(lo) : distance_at(lo);
}

struct Primitive {
  std::string name;
  ObstacleSpec spec;
  SignedDistance2d sd;
  Vec2 center;
  double size;        // a typical radius, to place test points
  double tolerance;   // of distances and nearest points (GJK on a curved surface converges, not ends)
  bool exact_inside;  // false: FCL's MPR depth (ellipsoid), checked as a conservative bound
};

std::vector<Primitive> primitives() {
  const Vec2 c(1.5, -0.7);
  const Vec2 ab(1.2, 0.5);
  const Vec2 wh(1.6, 0.6);
  const double angle = 0.6;
  const std::vector<Vec2> pentagon = {{0.0, 0.0}, {1.5, -0.3}, {2.2, 0.8}, {1.2, 1.9}, {-0.4, 1.2}};
  return {
      {"circle", ObstacleSpec::circle(c, 0.8), [=](const Vec2& p) { return circle_sd(p, c, 0.8); }, c, 0.8, 1e-9, true},
      {"ellipse", ObstacleSpec::ellipse(c, ab, angle), [=](const Vec2& p) { return ellipse_sd(p, c, ab, angle); }, c,
       0.85, 1e-7, false},
      {"rectangle", ObstacleSpec::rectangle(c, wh, angle), [=](const Vec2& p) { return rectangle_sd(p, c, wh, angle); },
       c, 0.85, 1e-9, true},
      {"polygon", ObstacleSpec::convex_polygon(pentagon), [=](const Vec2& p) { return polygon_sd(p, pentagon); },
       Vec2(0.9, 0.7), 1.0, 1e-9, true},
  };
}

// Points around the primitive, kept by the sign of the closed form: outside or (strictly) inside.
std::vector<Vec2> points_around(const Primitive& prim, bool inside) {
  std::vector<Vec2> points;
  for (double s : {0.15, 0.3, 0.5, 0.7, 0.9, 1.15, 1.6, 2.5, 4.0})
    for (int k = 0; k < 12; ++k) {
      const double t = 2.0 * kPi * (k + 0.37) / 12.0;
      const Vec2 p = prim.center + s * prim.size * Vec2(std::cos(t), std::sin(t));
      const double sd = prim.sd(p);
      if (inside ? sd < -0.02 : sd > 0.02) points.push_back(p);
    }
  return points;
}

// Central differences of a function of the plane along x and y.
Vec2 numeric_gradient(const std::function<double(const Vec2&)>& f, const Vec2& p, double h) {
  return {(f(p + Vec2(h, 0.0)) - f(p - Vec2(h, 0.0))) / (2.0 * h),
          (f(p + Vec2(0.0, h)) - f(p - Vec2(0.0, h))) / (2.0 * h)};
}

Vec2 numeric_gradient(const ObstacleMap& map, const Vec2& p, double h) {
  return numeric_gradient([&](const Vec2& x) { return map.distance(0, in_plane(x)).distance; }, p, h);
}

class PrimitiveDistance : public ::testing::TestWithParam<int> {
 protected:
  Primitive prim = primitives()[static_cast<std::size_t>(GetParam())];
};

TEST_P(PrimitiveDistance, OutsideMatchesClosedForm) {
  ObstacleMap map(kR);
  map.add(prim.spec);
  int apart = 0;
  for (const Vec2& p2 : points_around(prim, false)) {
    const Vec3 p = in_plane(p2);
    const double expected = prim.sd(p2) - kR;
    const DistanceQuery q = map.distance(0, p);
    SCOPED_TRACE(prim.name + " at (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ")");
    EXPECT_EQ(q.obstacle, 0);
    EXPECT_NEAR(q.distance, expected, prim.tolerance);
    EXPECT_NEAR(q.gradient.norm(), 1.0, 1e-12);
    EXPECT_EQ(q.gradient.z(), 0.0);
    EXPECT_EQ(q.obstacle_point.z(), 0.0);
    // The nearest point is in world coordinates, on the boundary, at the clearance + R.
    EXPECT_NEAR(prim.sd(q.obstacle_point.head<2>()), 0.0, prim.tolerance);
    if (expected > 0.0) {
      ++apart;
      EXPECT_NEAR((p - q.obstacle_point).norm(), q.distance + kR, prim.tolerance);
    }
    const Vec2 fd = numeric_gradient(map, p2, 1e-4);
    EXPECT_NEAR(q.gradient.x(), fd.x(), 1e-4);
    EXPECT_NEAR(q.gradient.y(), fd.y(), 1e-4);
  }
  EXPECT_GT(apart, 20);  // both the separated and the overlapping regime were exercised
}

TEST_P(PrimitiveDistance, PenetrationMatchesClosedForm) {
  ObstacleMap map(kR);
  map.add(prim.spec);
  ASSERT_GE(points_around(prim, true).size(), 12u);
  for (const Vec2& p2 : points_around(prim, true)) {
    const Vec3 p = in_plane(p2);
    const double expected = prim.sd(p2) - kR;
    const DistanceQuery q = map.distance(0, p);
    SCOPED_TRACE(prim.name + " at (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ")");
    EXPECT_NEAR(q.gradient.norm(), 1.0, 1e-12);
    EXPECT_EQ(q.gradient.z(), 0.0);
    EXPECT_NEAR(prim.sd(q.obstacle_point.head<2>()), 0.0, prim.tolerance);
    if (prim.exact_inside) {
      EXPECT_NEAR(q.distance, expected, 1e-9);
      const Vec2 fd = numeric_gradient(map, p2, 1e-5);
      EXPECT_NEAR(q.gradient.x(), fd.x(), 1e-5);
      EXPECT_NEAR(q.gradient.y(), fd.y(), 1e-5);
    } else {
      // Conservative (never shallower than the true depth), at most the largest semi-axis deep, and
      // escaping outwards.
      EXPECT_LE(q.distance, expected + 1e-9);
      EXPECT_GE(q.distance, -prim.spec.extent.maxCoeff() - kR);
      EXPECT_GT(q.gradient.head<2>().dot(numeric_gradient(prim.sd, p2, 1e-5)), 0.0);
    }
  }
}

// FCL's MPR depth inside an ellipse is continuous, also where the centre crosses the boundary.
TEST(ObstacleMapDistance, EllipsePenetrationIsContinuous) {
  ObstacleMap map(kR);
  map.add(ObstacleSpec::ellipse({0.0, 0.0}, {1.2, 0.5}, 0.0));
  const double step = 1e-3;
  double previous = map.distance(0, {-1.5, 0.2, 0.0}).distance;
  for (double x = -1.5 + step; x <= 1.5; x += step) {
    const double d = map.distance(0, {x, 0.2, 0.0}).distance;
    EXPECT_LT(std::abs(d - previous), 2.0 * step) << "at x = " << x;
    previous = d;
  }
}

INSTANTIATE_TEST_SUITE_P(Primitives, PrimitiveDistance, ::testing::Range(0, 4),
                         [](const ::testing::TestParamInfo<int>& param) {
                           return primitives()[static_cast<std::size_t>(param.param)].name;
                         });

TEST(ObstacleMapDistance, ContactIsZero) {
  ObstacleMap map(kR);
  map.add(ObstacleSpec::rectangle({0.0, 0.0}, {2.0, 1.0}, 0.0));
  const DistanceQuery q = map.distance(0, {1.0 + kR, 0.2, 0.0});
  EXPECT_NEAR(q.distance, 0.0, 1e-6);
  EXPECT_NEAR(q.gradient.x(), 1.0, 1e-6);
}

TEST(ObstacleMapDistance, CentresGiveFiniteUnitGradients) {
  ObstacleMap map(kR);
  map.add(ObstacleSpec::circle({1.0, 1.0}, 0.5));
  map.add(ObstacleSpec::ellipse({4.0, 1.0}, {0.6, 0.6}, 0.0));
  map.add(ObstacleSpec::rectangle({7.0, 1.0}, {1.0, 1.0}, 0.0));
  map.add(ObstacleSpec::convex_polygon({{9.0, 0.0}, {11.0, 0.0}, {11.0, 2.0}, {9.0, 2.0}}));
  const std::vector<Vec3> centres = {{1.0, 1.0, 0.0}, {4.0, 1.0, 0.0}, {7.0, 1.0, 0.0}, {10.0, 1.0, 0.0}};
  const std::vector<double> depths = {0.5, 0.6, 0.5, 1.0};
  for (int i = 0; i < 4; ++i) {
    const DistanceQuery q = map.distance(i, centres[static_cast<std::size_t>(i)]);
    SCOPED_TRACE(shape_kind_name(map.spec(i).kind));
    EXPECT_TRUE(q.gradient.allFinite());
    EXPECT_NEAR(q.gradient.norm(), 1.0, 1e-12);
    EXPECT_EQ(q.gradient.z(), 0.0);
    EXPECT_NEAR(q.distance, -depths[static_cast<std::size_t>(i)] - kR, 1e-4);
    EXPECT_TRUE(q.obstacle_point.allFinite());
  }
}

TEST(ObstacleMapDistance, SphereAndBoxIn3d) {
  ObstacleMap map(0.2);
  ObstacleSpec ball;
  ball.kind = ShapeKind::kSphere;
  ball.center = {1.0, 2.0, 3.0};
  ball.radius = 0.5;
  map.add(ball);
  ObstacleSpec box;
  box.kind = ShapeKind::kBox;
  box.center = {-1.0, 0.5, 2.0};
  box.extent = {1.0, 2.0, 0.6};
  box.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vec3(1.0, 2.0, -0.5).normalized()));
  map.add(box);
  const auto box_sd = [&](const Vec3& p) {
    const Vec3 q = (box.orientation.conjugate() * (p - box.center)).cwiseAbs() - 0.5 * box.extent;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  };
  for (const Vec3& p : {Vec3(2.0, 2.5, 3.3), Vec3(1.1, 2.0, 2.9), Vec3(0.0, -1.0, 1.0), Vec3(-1.0, 0.6, 2.1)}) {
    const DistanceQuery qs = map.distance(0, p);
    EXPECT_NEAR(qs.distance, (p - ball.center).norm() - 0.7, 1e-12);
    EXPECT_LT((qs.gradient - (p - ball.center).normalized()).norm(), 1e-12);
    const DistanceQuery qb = map.distance(1, p);
    EXPECT_NEAR(qb.distance, box_sd(p) - 0.2, 1e-12);
    EXPECT_NEAR(box_sd(qb.obstacle_point), 0.0, 1e-12);  // world frame, on the rotated box
  }
}

// A cube given as 8 corners plus points inside and on its faces and edges: the hull is the cube.
TEST(ObstacleMapDistance, PolytopeHullIn3d) {
  const Eigen::Quaterniond rotation(Eigen::AngleAxisd(0.9, Vec3(0.3, -1.0, 0.4).normalized()));
  const Vec3 center(0.5, -0.2, 1.0);
  ObstacleSpec cube;
  cube.kind = ShapeKind::kConvexPolytope;
  std::vector<Vec3> local;
  for (int k = 0; k < 8; ++k) local.emplace_back(k & 1 ? 0.5 : -0.5, k & 2 ? 0.5 : -0.5, k & 4 ? 0.5 : -0.5);
  local.insert(local.end(), {Vec3(0.1, 0.2, -0.1), Vec3(0.5, 0.0, 0.0), Vec3(0.5, 0.5, 0.0), Vec3(0.0, 0.0, 0.0)});
  for (const Vec3& v : local) cube.vertices.push_back(center + rotation * v);
  ObstacleMap map(0.1);
  map.add(cube);
  const auto cube_sd = [&](const Vec3& p) {
    const Vec3 q = (rotation.conjugate() * (p - center)).cwiseAbs() - Vec3::Constant(0.5);
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  };
  for (const Vec3& p : {Vec3(2.0, 0.0, 1.0), Vec3(0.5, 1.0, 2.0), Vec3(-0.6, -0.7, 0.2), Vec3(0.6, -0.1, 1.1)}) {
    const DistanceQuery q = map.distance(0, p);
    EXPECT_NEAR(q.distance, cube_sd(p) - 0.1, 1e-12);
    EXPECT_NEAR(q.gradient.norm(), 1.0, 1e-12);
  }
}

// The hull of a random cloud, checked through the support function of the input points alone:
// outside a convex set, distance = g . p - max_i g . v_i for the true unit gradient g.
TEST(ObstacleMapDistance, PolytopeHullOfRandomCloud) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int cloud = 0; cloud < 5; ++cloud) {
    ObstacleSpec spec;
    spec.kind = ShapeKind::kConvexPolytope;
    for (int k = 0; k < 30; ++k)
      spec.vertices.push_back(Vec3(normal(rng), normal(rng), normal(rng)) + Vec3(1.0, 2.0, 3.0));
    ObstacleMap map(0.1);
    map.add(spec);
    for (int k = 0; k < 50; ++k) {
      const Vec3 p =
          Vec3(1.0, 2.0, 3.0) + (4.0 + normal(rng)) * Vec3(normal(rng), normal(rng), normal(rng)).normalized();
      const DistanceQuery q = map.distance(0, p);
      double support = -1e300;
      for (const Vec3& v : spec.vertices) support = std::max(support, q.gradient.dot(v));
      EXPECT_NEAR(q.distance + 0.1, q.gradient.dot(p) - support, 1e-9);
    }
    for (const Vec3& v : spec.vertices) EXPECT_LE(map.distance(0, v).distance, -0.1 + 1e-9);  // hull holds the cloud
  }
}

}  // namespace
}  // namespace fg::geometry
