// ObstacleMap queries: one primitive through FCL, and the broadphase over growing circle maps.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "common/geometry/obstacle_map.h"

namespace fg::geometry {
namespace {

constexpr double kR = 0.375;

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

ObstacleSpec primitive(int kind) {
  switch (kind) {
    case 0:
      return ObstacleSpec::circle({0.0, 0.0}, 0.8);
    case 1:
      return ObstacleSpec::ellipse({0.0, 0.0}, {1.2, 0.5}, 0.6);
    case 2:
      return ObstacleSpec::rectangle({0.0, 0.0}, {1.6, 0.6}, 0.6);
    default:
      return ObstacleSpec::convex_polygon({{-0.9, -0.7}, {0.6, -1.0}, {1.3, 0.1}, {0.3, 1.2}, {-1.3, 0.5}});
  }
}

enum Regime { kApart, kOverlapping, kCentreInside };

Vec3 query_point(const ObstacleMap& map, int regime) {
  const Vec3 direction = Vec3(1.0, 0.3, 0.0).normalized();
  if (regime == kApart) return 3.0 * direction;
  if (regime == kCentreInside) return 0.1 * direction;
  double s = 0.0;
  while (map.distance(0, s * direction).distance < -kR) s += 1e-3;  // walk out to the boundary
  return (s + 0.5 * kR) * direction;                                // ball overlaps, centre outside
}

bool in_regime(double distance, int regime) {
  if (regime == kApart) return distance > 0.0;
  if (regime == kOverlapping) return distance < 0.0 && distance > -kR;
  return distance < -kR;
}

// Arguments: primitive (0 circle, 1 ellipse, 2 rectangle, 3 pentagon), regime.
void BM_Distance(benchmark::State& state) {
  ObstacleMap map(kR);
  map.add(primitive(static_cast<int>(state.range(0))));
  const int regime = static_cast<int>(state.range(1));
  const Vec3 p = query_point(map, regime);
  if (!in_regime(map.distance(0, p).distance, regime)) state.SkipWithError("query point not in its regime");
  for (auto _ : state) benchmark::DoNotOptimize(map.distance(0, p));
  const char* names[] = {" apart", " overlapping", " centre inside"};
  state.SetLabel(std::string(shape_kind_name(map.spec(0).kind)) + names[regime]);
}
BENCHMARK(BM_Distance)->ArgsProduct({{0, 1, 2, 3}, {0, 1, 2}});

// Paper-like density: 15 circles in 9 m x 9 m, the side growing with sqrt(count).
ObstacleMap circle_map(int count, std::mt19937& rng) {
  const double side = 9.0 * std::sqrt(count / 15.0);
  std::uniform_real_distribution<double> position(0.0, side), radius(0.3, 0.8);
  ObstacleMap map(kR);
  for (int i = 0; i < count; ++i) map.add(ObstacleSpec::circle({position(rng), position(rng)}, radius(rng)));
  return map;
}

std::vector<Vec3> points_in(double side, std::mt19937& rng) {
  std::uniform_real_distribution<double> position(0.0, side);
  std::vector<Vec3> points(1024);
  for (auto& p : points) p = {position(rng), position(rng), 0.0};
  return points;
}

void BM_MinDistanceCircles(benchmark::State& state) {
  std::mt19937 rng(42);
  const int count = static_cast<int>(state.range(0));
  const ObstacleMap map = circle_map(count, rng);
  const std::vector<Vec3> points = points_in(9.0 * std::sqrt(count / 15.0), rng);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(map.min_distance(points[k]));
    k = (k + 1) % points.size();
  }
}
BENCHMARK(BM_MinDistanceCircles)->Arg(15)->Arg(100)->Arg(1000);

void BM_NearestCircles(benchmark::State& state) {
  std::mt19937 rng(42);
  const ObstacleMap map = circle_map(15, rng);
  const std::vector<Vec3> points = points_in(9.0, rng);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(map.nearest(points[k]));
    k = (k + 1) % points.size();
  }
}
BENCHMARK(BM_NearestCircles);

// The navigation field's query: every obstacle within ζ = 0.75 m.
void BM_WithinCircles(benchmark::State& state) {
  std::mt19937 rng(42);
  const ObstacleMap map = circle_map(15, rng);
  const std::vector<Vec3> points = points_in(9.0, rng);
  std::vector<DistanceQuery> out;
  std::size_t k = 0;
  for (auto _ : state) {
    map.within(points[k], 0.75, out);
    benchmark::DoNotOptimize(out.data());
    k = (k + 1) % points.size();
  }
}
BENCHMARK(BM_WithinCircles);

// Building a map one add() at a time (each add rebuilds the grid).
void BM_BuildCircleMap(benchmark::State& state) {
  for (auto _ : state) {
    std::mt19937 rng(42);
    benchmark::DoNotOptimize(circle_map(static_cast<int>(state.range(0)), rng));
  }
}
BENCHMARK(BM_BuildCircleMap)->Arg(15)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fg::geometry
