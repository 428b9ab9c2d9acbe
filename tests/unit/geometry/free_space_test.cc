// Support points, gaps between obstacles, the free-space grid's shortest ways, and the sensed part of
// a world: the geometry the committed-side navigation field and the arrival benchmark stand on.
#include "common/geometry/free_space_grid.h"
#include "common/geometry/sensed_world.h"
#include "common/geometry/support.h"

#include <gtest/gtest.h>

#include <cmath>

namespace fg::geometry {
namespace {

TEST(SupportPoint, IsTheFarthestPointAlongTheDirection) {
  EXPECT_LT((support_point(ObstacleSpec::circle({1, 2}, 0.5), {0, 3, 0}) - Eigen::Vector3d(1, 2.5, 0)).norm(), 1e-12);
  // A box 2 × 1 turned 90°: along +x its corner at x = 1 + 0.5.
  const auto box = ObstacleSpec::rectangle({1, 0}, {2, 1}, M_PI / 2);
  EXPECT_NEAR(support_point(box, {1, 0.1, 0}).x(), 1.5, 1e-12);
  EXPECT_NEAR(support_point(box, {1, 0.1, 0}).y(), 1.0, 1e-12);
  // An ellipse with semi-axes 2 (x) and 1 (y): along (1, 1) the point where the normal is (1, 1).
  const Eigen::Vector3d e = support_point(ObstacleSpec::ellipse({0, 0}, {2, 1}, 0.0), {1, 1, 0});
  EXPECT_NEAR(e.x() * e.x() / 4 + e.y() * e.y(), 1.0, 1e-12);
  EXPECT_NEAR((e.x() / 4) / e.y(), 1.0, 1e-12);  // the gradient (x/a², y/b²) is parallel to (1, 1)
  const auto polygon = ObstacleSpec::convex_polygon({{0, 0}, {2, 0}, {1, 3}});
  EXPECT_LT((support_point(polygon, {0, 1, 0}) - Eigen::Vector3d(1, 3, 0)).norm(), 1e-12)
      << support_point(polygon, {0, 1, 0});
  EXPECT_NEAR(bounding_radius(ObstacleSpec::rectangle({0, 0}, {2, 1}, 0.3)), std::hypot(1.0, 0.5), 1e-12);
}

TEST(GapBetween, MatchesTheClosedFormAndIsZeroOrLessWhenTheyOverlap) {
  ObstacleMap map(0.375);
  map.add(ObstacleSpec::circle({0, 0}, 1.0));
  map.add(ObstacleSpec::circle({3, 0}, 1.0));                   // 1 m apart
  map.add(ObstacleSpec::rectangle({0, 2.5}, {1.0, 1.0}, 0.0));  // 1.5 − 1 = 1 m above the first, corner-free face
  map.add(ObstacleSpec::rectangle({3, 1.2}, {1.0, 0.6}, 0.0));  // overlaps the second
  EXPECT_NEAR(gap_between(map, 0, 1), 1.0, 1e-5);
  EXPECT_NEAR(gap_between(map, 0, 2), 1.0, 1e-5);
  EXPECT_LE(gap_between(map, 1, 3), 1e-6);
}

TEST(FreeSpaceGrid, ShortestWayRoundAWallAndNoneIntoAClosedBox) {
  ObstacleMap map(0.375);
  map.add(ObstacleSpec::rectangle({0, 0}, {0.2, 4.0}, 0.0));  // a wall across x = 0, from y = −2 to 2
  const FreeSpaceGrid grid(map, {-4, -5}, {4, 5}, 0.05, 0.07);
  const auto way = grid.path_length({-2, 0}, {2, 0});
  ASSERT_TRUE(way.has_value());
  // The taut string round the wall's end inflated by ρ = R + δ: a tangent from (∓2, 0) to the circle
  // of radius ρ about the end's corner (∓0.1, 2), the arc over it, and the 0.2 m across the top.
  const double rho = 0.375 + 0.07, d = std::hypot(1.9, 2.0);
  const double taut = 2.0 * (std::sqrt(d * d - rho * rho) + rho * (std::atan2(2.0, 1.9) + std::asin(rho / d))) + 0.2;
  EXPECT_GT(*way, taut);
  EXPECT_LT(*way, 1.027 * taut);
  EXPECT_FALSE(grid.free_at({0, 0}));
  ObstacleMap closed(0.375);
  for (const auto& [c, size] : std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>{
           {{0, 2}, {4.2, 0.2}}, {{0, -2}, {4.2, 0.2}}, {{2, 0}, {0.2, 4.2}}, {{-2, 0}, {0.2, 4.2}}})
    closed.add(ObstacleSpec::rectangle(c, size, 0.0));
  const FreeSpaceGrid boxed(closed, {-4, -4}, {4, 4}, 0.05, 0.07);
  EXPECT_FALSE(boxed.path_length({0, 0}, {3.5, 0}).has_value());
  EXPECT_TRUE(boxed.path_length({0, 0}, {0.5, 0.5}).has_value());
}

TEST(SensedWorld, ObstaclesEnterWithinTheRadiusAndKeepTheTruthsOrder) {
  ObstacleMap truth(0.375);
  truth.add(ObstacleSpec::circle({5, 0}, 0.5));
  truth.add(ObstacleSpec::circle({2, 0}, 0.5));
  truth.add(ObstacleSpec::circle({9, 0}, 0.5));
  SensedWorld sensed(truth, 2.0);
  EXPECT_TRUE(sensed.sense({0, 0, 0}));  // the second: 2 − 0.5 − 0.375 = 1.125 <= 2
  EXPECT_EQ(sensed.known_ids(), std::vector<std::uint32_t>{1});
  EXPECT_FALSE(sensed.sense({0.1, 0, 0}));
  EXPECT_TRUE(sensed.sense({2.5, 0, 0}));
  EXPECT_EQ(sensed.known_ids(), (std::vector<std::uint32_t>{0, 1}));
  const ObstacleMap known = sensed.known_map();
  ASSERT_EQ(known.size(), 2);
  EXPECT_EQ(known.spec(0).center, truth.spec(0).center);
  SensedWorld all(truth, 0.0);
  EXPECT_EQ(all.known_count(), 3);
}

}  // namespace
}  // namespace fg::geometry
