// nearest(), min_distance() and within() against brute force over every obstacle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/geometry/obstacle_map.h"

namespace fg::geometry {
namespace {

constexpr double kR = 0.375;
constexpr double kPi = 3.14159265358979323846;

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

class RandomMap {
 public:
  RandomMap(int count, double side, unsigned seed) : map_(kR), side_(side), rng_(seed) {
    for (int i = 0; i < count; ++i) map_.add(random_spec(i));
  }
  const ObstacleMap& map() const { return map_; }

  // Points of the map's square and around it, some far away, inside obstacles and off the plane.
  std::vector<Vec3> query_points(int count) {
    std::vector<Vec3> points;
    for (int k = 0; k < count; ++k) {
      switch (k % 5) {
        case 0:
        case 1:
          points.emplace_back(uniform(-0.2, 1.2) * side_, uniform(-0.2, 1.2) * side_, 0.0);
          break;
        case 2: {  // inside (or near the middle of) an obstacle
          const ObstacleSpec& s = map_.spec(k % map_.size());
          points.push_back(s.center + Vec3(uniform(-0.1, 0.1), uniform(-0.1, 0.1), 0.0));
          break;
        }
        case 3:
          points.emplace_back(uniform(-10.0, 10.0) * side_, uniform(-10.0, 10.0) * side_, 0.0);
          break;
        default:
          points.emplace_back(uniform(0.0, 1.0) * side_, uniform(0.0, 1.0) * side_, uniform(-1.0, 1.0));
          break;
      }
    }
    return points;
  }

 private:
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }

  ObstacleSpec random_spec(int i) {
    const Vec2 c(uniform(0.0, side_), uniform(0.0, side_));
    const double angle = uniform(-kPi, kPi);
    switch (i % 6) {
      case 0:
        return ObstacleSpec::circle(c, uniform(0.1, 1.0));
      case 1:
        return ObstacleSpec::ellipse(c, {uniform(0.1, 1.0), uniform(0.1, 1.0)}, angle);
      case 2:
        return ObstacleSpec::rectangle(c, {uniform(0.2, 2.0), uniform(0.2, 2.0)}, angle);
      case 3: {  // jittered angles on an ellipse: strictly convex
        const int n = 3 + i % 6;
        const Vec2 radii(uniform(0.2, 1.0), uniform(0.2, 1.0));
        std::vector<Vec2> v;
        for (int k = 0; k < n; ++k) {
          const double t = 2.0 * kPi * (k + 0.5 + uniform(-0.3, 0.3)) / n;
          v.push_back(c + Eigen::Rotation2Dd(angle) * radii.cwiseProduct(Vec2(std::cos(t), std::sin(t))));
        }
        return ObstacleSpec::convex_polygon(v);
      }
      case 4: {  // a long wall over many grid cells
        return ObstacleSpec::rectangle(c, {uniform(0.05 * side_, 0.3 * side_), 0.2}, angle);
      }
      default: {  // a 3D sphere off the plane
        ObstacleSpec s = ObstacleSpec::circle(c, uniform(0.2, 1.0));
        s.center.z() = uniform(-1.0, 1.0);
        return s;
      }
    }
  }

  ObstacleMap map_;
  double side_;
  std::mt19937 rng_;
};

std::vector<double> brute_force(const ObstacleMap& map, const Vec3& p) {
  std::vector<double> d;
  for (int i = 0; i < map.size(); ++i) d.push_back(map.distance(i, p).distance);
  return d;
}

void expect_agrees_with_brute_force(const ObstacleMap& map, const std::vector<Vec3>& points) {
  std::vector<DistanceQuery> found;
  int inside = 0;
  for (const Vec3& p : points) {
    SCOPED_TRACE("at (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " + std::to_string(p.z()) + ")");
    const std::vector<double> d = brute_force(map, p);
    const double best = *std::min_element(d.begin(), d.end());
    if (best < -kR) ++inside;

    const DistanceQuery q = map.nearest(p);
    EXPECT_EQ(q.distance, best);
    ASSERT_GE(q.obstacle, 0);
    EXPECT_EQ(d[static_cast<std::size_t>(q.obstacle)], best);
    EXPECT_EQ(map.min_distance(p), best);

    for (double cutoff : {-0.5, 0.0, 0.75, 3.0}) {
      map.within(p, cutoff, found);
      std::set<int> expected, got;
      for (int i = 0; i < map.size(); ++i)
        if (d[static_cast<std::size_t>(i)] <= cutoff) expected.insert(i);
      for (const DistanceQuery& f : found) {
        got.insert(f.obstacle);
        EXPECT_EQ(f.distance, d[static_cast<std::size_t>(f.obstacle)]);
      }
      EXPECT_EQ(got, expected) << "cutoff " << cutoff;
      EXPECT_EQ(got.size(), found.size()) << "an obstacle reported twice";
      EXPECT_TRUE(std::is_sorted(found.begin(), found.end(), [](const DistanceQuery& a, const DistanceQuery& b) {
        return a.distance < b.distance;
      }));
    }
  }
  EXPECT_GT(inside, 0);  // some points had the vehicle's centre inside an obstacle
}

TEST(ObstacleMapBroadphase, FifteenMixedObstacles) {
  for (unsigned seed : {1u, 2u, 3u}) {
    RandomMap random(15, 9.0, seed);
    expect_agrees_with_brute_force(random.map(), random.query_points(200));
  }
}

TEST(ObstacleMapBroadphase, ThousandMixedObstacles) {
  RandomMap random(1000, 100.0, 7u);
  expect_agrees_with_brute_force(random.map(), random.query_points(300));
}

TEST(ObstacleMapBroadphase, SingleObstacle) {
  ObstacleMap map(kR);
  map.add(ObstacleSpec::circle({2.0, 3.0}, 0.5));
  for (const Vec3& p : {Vec3(2.0, 3.0, 0.0), Vec3(-50.0, 3.0, 0.0), Vec3(2.2, 3.1, 0.0), Vec3(1e6, -1e6, 0.0)})
    EXPECT_EQ(map.min_distance(p), map.distance(0, p).distance);
}

TEST(ObstacleMapBroadphase, CoincidentObstacles) {
  ObstacleMap map(kR);
  for (int i = 0; i < 5; ++i) map.add(ObstacleSpec::circle({1.0, 1.0}, 0.5 + 0.1 * i));
  std::vector<DistanceQuery> out;
  map.within({3.0, 1.0, 0.0}, 10.0, out);
  ASSERT_EQ(out.size(), 5u);
  EXPECT_EQ(out.front().obstacle, 4);  // the largest is nearest
  EXPECT_DOUBLE_EQ(map.min_distance({3.0, 1.0, 0.0}), 2.0 - 0.9 - kR);
}

// Concurrent queries on one map (run under TSan to catch shared mutable state).
TEST(ObstacleMapBroadphase, QueriesFromSeveralThreadsAgree) {
  RandomMap random(100, 30.0, 11u);
  const ObstacleMap& map = random.map();
  const std::vector<Vec3> points = random.query_points(200);
  std::vector<double> serial;
  for (const Vec3& p : points) serial.push_back(map.min_distance(p));
  std::vector<std::vector<double>> parallel(4);
  std::vector<std::thread> threads;
  for (auto& result : parallel)
    threads.emplace_back([&map, &points, &result] {
      for (const Vec3& p : points) result.push_back(map.min_distance(p));
    });
  for (auto& t : threads) t.join();
  for (const auto& result : parallel) EXPECT_EQ(result, serial);
}

}  // namespace
}  // namespace fg::geometry
