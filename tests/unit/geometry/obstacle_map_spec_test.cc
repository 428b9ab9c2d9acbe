// Specs, validation, versioning and the empty map.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/geometry/obstacle_map.h"

namespace fg::geometry {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

// validate() throws std::invalid_argument whose message contains `fragment`.
void expect_invalid(const ObstacleSpec& spec, const std::string& fragment) {
  try {
    validate(spec);
    ADD_FAILURE() << "accepted a spec that should fail with \"" << fragment << "\"";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(ObstacleSpec, PlanarFactoriesLiveInThePlane) {
  const ObstacleSpec c = ObstacleSpec::circle({1.0, 2.0}, 0.5);
  EXPECT_EQ(c.kind, ShapeKind::kSphere);
  EXPECT_EQ(c.center, Vec3(1.0, 2.0, 0.0));
  EXPECT_EQ(c.radius, 0.5);

  const ObstacleSpec e = ObstacleSpec::ellipse({1.0, 2.0}, {0.7, 0.3}, 0.4);
  EXPECT_EQ(e.kind, ShapeKind::kEllipsoid);
  EXPECT_EQ(e.extent, Vec3(0.7, 0.3, 0.7));
  EXPECT_NEAR(e.orientation.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Vec3::UnitZ()))), 0.0, 1e-12);

  const ObstacleSpec r = ObstacleSpec::rectangle({1.0, 2.0}, {0.8, 0.2}, -0.3);
  EXPECT_EQ(r.kind, ShapeKind::kBox);
  EXPECT_EQ(r.extent, Vec3(0.8, 0.2, 1.6));

  const ObstacleSpec p = ObstacleSpec::convex_polygon({{0.0, 0.0}, {2.0, 0.0}, {0.0, 1.0}});
  EXPECT_EQ(p.kind, ShapeKind::kConvexPolytope);
  ASSERT_EQ(p.vertices.size(), 3u);
  EXPECT_EQ(p.vertices[1], Vec3(2.0, 0.0, 0.0));
  for (const auto& spec : {c, e, r, p}) EXPECT_NO_THROW(validate(spec)) << shape_kind_name(spec.kind);
}

TEST(ObstacleSpec, ClockwisePolygonIsAccepted) {
  EXPECT_NO_THROW(validate(ObstacleSpec::convex_polygon({{0.0, 0.0}, {0.0, 1.0}, {1.0, 1.0}, {1.0, 0.0}})));
}

TEST(ObstacleSpec, ValidateRejectsBadNumbers) {
  expect_invalid(ObstacleSpec::circle({0.0, 0.0}, 0.0), "radius");
  expect_invalid(ObstacleSpec::circle({0.0, 0.0}, -1.0), "radius");
  expect_invalid(ObstacleSpec::circle({0.0, 0.0}, kNan), "radius");
  expect_invalid(ObstacleSpec::circle({0.0, 0.0}, kInf), "radius");
  expect_invalid(ObstacleSpec::circle({kNan, 0.0}, 1.0), "centre");
  expect_invalid(ObstacleSpec::circle({0.0, kInf}, 1.0), "centre");
  expect_invalid(ObstacleSpec::ellipse({0.0, 0.0}, {1.0, 0.0}, 0.0), "semi-axes");
  expect_invalid(ObstacleSpec::ellipse({0.0, 0.0}, {1.0, kInf}, 0.0), "semi-axes");
  expect_invalid(ObstacleSpec::rectangle({0.0, 0.0}, {-1.0, 1.0}, 0.0), "side lengths");
  expect_invalid(ObstacleSpec::rectangle({0.0, 0.0}, {1.0, 1.0}, kNan), "orientation");
  ObstacleSpec box = ObstacleSpec::rectangle({0.0, 0.0}, {1.0, 1.0}, 0.0);
  box.orientation = Eigen::Quaterniond(1.0, 0.0, 0.0, 0.1);  // norm 1.005
  expect_invalid(box, "unit quaternion");
  box.orientation = Eigen::Quaterniond(0.70710678, 0.0, 0.0, 0.70710678);  // unit to 1e-8: accepted
  EXPECT_NO_THROW(validate(box));
}

TEST(ObstacleSpec, ValidateRejectsBadPolygons) {
  expect_invalid(ObstacleSpec::convex_polygon({{0.0, 0.0}, {1.0, 0.0}}), "at least 3");
  expect_invalid(ObstacleSpec::convex_polygon({{0.0, 0.0}, {1.0, 0.0}, {2.0, 0.0}}), "not strictly convex");
  // Reflex vertex at (0.5, 0.2).
  expect_invalid(ObstacleSpec::convex_polygon({{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.5, 0.2}, {0.0, 1.0}}),
                 "not strictly convex");
  // Collinear triple along the bottom edge.
  expect_invalid(ObstacleSpec::convex_polygon({{0.0, 0.0}, {0.5, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}}),
                 "not strictly convex");
  // Repeated vertex.
  expect_invalid(ObstacleSpec::convex_polygon({{0.0, 0.0}, {1.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}}), "not strictly convex");
  // A pentagram: every turn has the same sign, but it winds twice.
  std::vector<Vec2> star;
  for (int k = 0; k < 5; ++k) star.emplace_back(std::cos(k * 4.0 * kPi / 5.0), std::sin(k * 4.0 * kPi / 5.0));
  expect_invalid(ObstacleSpec::convex_polygon(star), "not strictly convex");
  ObstacleSpec nan_vertex = ObstacleSpec::convex_polygon({{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}});
  nan_vertex.vertices[1].x() = kNan;
  expect_invalid(nan_vertex, "not finite");
}

TEST(ObstacleSpec, ValidateRejectsBad3dPolytopes) {
  ObstacleSpec flat;
  flat.kind = ShapeKind::kConvexPolytope;
  flat.vertices = {{0.0, 0.0, 1.0}, {1.0, 0.0, 1.0}, {1.0, 1.0, 1.0}, {0.0, 1.0, 1.0}};
  expect_invalid(flat, "coplanar");
  ObstacleSpec few = flat;
  few.vertices = {{0.0, 0.0, 1.0}, {1.0, 0.0, 1.0}, {1.0, 1.0, 2.0}};
  expect_invalid(few, "at least 4");
  ObstacleSpec many = flat;
  many.vertices.clear();
  for (int k = 0; k <= kMaxPolytopeVertices; ++k) many.vertices.emplace_back(std::cos(k), std::sin(k), 0.01 * k + 1.0);
  expect_invalid(many, "at most");
}

TEST(ObstacleMap, RejectsBadVehicleRadius) {
  EXPECT_THROW(ObstacleMap(0.0), std::invalid_argument);
  EXPECT_THROW(ObstacleMap(-0.3), std::invalid_argument);
  EXPECT_THROW(ObstacleMap{kNan}, std::invalid_argument);
  EXPECT_THROW(ObstacleMap{kInf}, std::invalid_argument);
  EXPECT_EQ(ObstacleMap(0.375).vehicle_radius(), 0.375);
}

TEST(ObstacleMap, EmptyMap) {
  const ObstacleMap map(0.375);
  EXPECT_EQ(map.size(), 0);
  const DistanceQuery q = map.nearest({1.0, 2.0, 0.0});
  EXPECT_EQ(q.obstacle, -1);
  EXPECT_EQ(q.distance, kInf);
  EXPECT_EQ(map.min_distance({1.0, 2.0, 0.0}), kInf);
  std::vector<DistanceQuery> out(3);
  map.within({1.0, 2.0, 0.0}, kInf, out);
  EXPECT_TRUE(out.empty());
  EXPECT_THROW(map.spec(0), std::out_of_range);
  EXPECT_THROW(map.distance(0, {0.0, 0.0, 0.0}), std::out_of_range);
}

TEST(ObstacleMap, VersionChangesOnEveryChangeAndCopiesKeepIt) {
  ObstacleMap map(0.375);
  std::vector<std::uint64_t> seen = {map.version()};
  EXPECT_EQ(map.add(ObstacleSpec::circle({0.0, 0.0}, 1.0)), 0);
  seen.push_back(map.version());
  EXPECT_EQ(map.add(ObstacleSpec::rectangle({3.0, 0.0}, {1.0, 1.0}, 0.0)), 1);
  seen.push_back(map.version());
  map.clear();
  EXPECT_EQ(map.size(), 0);
  seen.push_back(map.version());
  map.add(ObstacleSpec::circle({0.0, 0.0}, 1.0));
  seen.push_back(map.version());
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_NE(seen[i], seen[i - 1]);

  const ObstacleMap copy(map);
  EXPECT_EQ(copy.version(), map.version());
  EXPECT_EQ(copy.size(), 1);
  ObstacleMap assigned(1.0);
  assigned = map;
  EXPECT_EQ(assigned.version(), map.version());
  EXPECT_EQ(assigned.vehicle_radius(), 0.375);
  ObstacleMap moved(std::move(assigned));
  EXPECT_EQ(moved.version(), map.version());
  EXPECT_DOUBLE_EQ(moved.min_distance({3.0, 0.0, 0.0}), 2.0 - 0.375);

  // A copy is independent of later changes to the original.
  map.add(ObstacleSpec::circle({3.0, 0.0}, 0.5));
  EXPECT_NE(copy.version(), map.version());
  EXPECT_DOUBLE_EQ(copy.min_distance({3.0, 0.0, 0.0}), 2.0 - 0.375);
  EXPECT_DOUBLE_EQ(map.min_distance({3.0, 0.0, 0.0}), -0.5 - 0.375);
}

TEST(ObstacleMap, RejectedAddLeavesTheMapUnchanged) {
  ObstacleMap map(0.375);
  map.add(ObstacleSpec::circle({0.0, 0.0}, 1.0));
  const std::uint64_t version = map.version();
  EXPECT_THROW(map.add(ObstacleSpec::circle({0.0, 0.0}, -1.0)), std::invalid_argument);
  EXPECT_EQ(map.version(), version);
  EXPECT_EQ(map.size(), 1);
}

TEST(ObstacleMap, SpecIsKept) {
  ObstacleMap map(0.375);
  map.add(ObstacleSpec::ellipse({1.0, 2.0}, {0.7, 0.3}, 0.4));
  EXPECT_EQ(map.spec(0).kind, ShapeKind::kEllipsoid);
  EXPECT_EQ(map.spec(0).center, Vec3(1.0, 2.0, 0.0));
  EXPECT_EQ(map.spec(0).extent, Vec3(0.7, 0.3, 0.7));
}

TEST(ObstacleMap, NonFinitePositionThrows) {
  ObstacleMap map(0.375);
  map.add(ObstacleSpec::circle({0.0, 0.0}, 1.0));
  std::vector<DistanceQuery> out;
  EXPECT_THROW(map.min_distance({kNan, 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(map.nearest({0.0, kInf, 0.0}), std::invalid_argument);
  EXPECT_THROW(map.within({0.0, 0.0, kNan}, 1.0, out), std::invalid_argument);
  EXPECT_THROW(map.distance(0, {kNan, 0.0, 0.0}), std::invalid_argument);
}

}  // namespace
}  // namespace fg::geometry
