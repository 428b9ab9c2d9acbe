#include "services/fgctl/arrival_worlds.h"

#include "common/geometry/free_space_grid.h"
#include "common/geometry/obstacle_map.h"
#include "common/geometry/support.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>

namespace fg::fgctl {
namespace {

constexpr double kField = 10.0;      // the field is [0, 10] × [0, 10] m
constexpr double kGridCell = 0.05;   // [m], for reachability and the shortest way
constexpr double kGridBorder = 2.0;  // the grid reaches this far beyond the field [m]
constexpr double kSpareGap = 0.15;   // Assumption 6 worlds: gaps at least the vehicle's width + margins + this [m]
constexpr double kDenseSpareGap = 0.05;
constexpr double kMinLeg = 3.0;  // a target is at least this far (along the free space) from the one before [m]
constexpr int kTargets = 3;
constexpr double kSettleSeconds = 6.0;  // per target, beyond the shortest way flown at the speed limit, tripled

struct Shape {
  geometry::ObstacleSpec spec;
  std::string text;  // the scenario's `obstacles { ... }` shape field
};

std::string num(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4f", x);
  return buffer;
}

// Points on the boundary of a planar primitive, about `spacing` apart.
std::vector<Eigen::Vector3d> boundary_points(const geometry::ObstacleSpec& spec, double spacing) {
  std::vector<Eigen::Vector3d> points;
  auto edge = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    for (int i = 0; i < n; ++i) points.push_back(a + (b - a) * (static_cast<double>(i) / n));
  };
  const Eigen::Matrix3d rotation = spec.orientation.toRotationMatrix();
  switch (spec.kind) {
    case geometry::ShapeKind::kSphere:
    case geometry::ShapeKind::kEllipsoid: {
      const Eigen::Vector2d axes = spec.kind == geometry::ShapeKind::kSphere ? Eigen::Vector2d(spec.radius, spec.radius)
                                                                             : Eigen::Vector2d(spec.extent.head<2>());
      const int n = std::max(16, static_cast<int>(std::ceil(2.0 * M_PI * axes.maxCoeff() / spacing)));
      for (int i = 0; i < n; ++i) {
        const double t = 2.0 * M_PI * i / n;
        points.push_back(spec.center + rotation * Eigen::Vector3d(axes.x() * std::cos(t), axes.y() * std::sin(t), 0.0));
      }
      break;
    }
    case geometry::ShapeKind::kBox: {
      const double w = 0.5 * spec.extent.x(), h = 0.5 * spec.extent.y();
      const std::vector<Eigen::Vector3d> corners{{-w, -h, 0}, {w, -h, 0}, {w, h, 0}, {-w, h, 0}};
      for (int i = 0; i < 4; ++i)
        edge(spec.center + rotation * corners[i], spec.center + rotation * corners[(i + 1) % 4]);
      break;
    }
    case geometry::ShapeKind::kConvexPolytope:
      for (std::size_t i = 0; i < spec.vertices.size(); ++i)
        edge(spec.vertices[i], spec.vertices[(i + 1) % spec.vertices.size()]);
      break;
  }
  return points;
}

// The distance between two planar primitives (negative: they overlap), to within the sampling.
double gap(const geometry::ObstacleSpec& a, const geometry::ObstacleSpec& b) {
  constexpr double kPoint = 1e-6;  // the map measures from a ball: one this small, added back
  geometry::ObstacleMap map_a(kPoint), map_b(kPoint);
  map_a.add(a);
  map_b.add(b);
  double d = std::numeric_limits<double>::infinity();
  for (const auto& p : boundary_points(a, 0.02)) d = std::min(d, map_b.min_distance(p));
  for (const auto& p : boundary_points(b, 0.02)) d = std::min(d, map_a.min_distance(p));
  return d + kPoint;
}

class Generator {
 public:
  explicit Generator(std::uint64_t seed) : random_(seed) {}

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(random_); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(random_); }
  Eigen::Vector2d point(double margin) { return {uniform(margin, kField - margin), uniform(margin, kField - margin)}; }

  Shape circle(const Eigen::Vector2d& c, double radius) {
    return {geometry::ObstacleSpec::circle(c, radius),
            "circle { center: [" + num(c.x()) + ", " + num(c.y()) + "] radius: " + num(radius) + " }"};
  }
  Shape ellipse(const Eigen::Vector2d& c, const Eigen::Vector2d& axes, double angle) {
    return {geometry::ObstacleSpec::ellipse(c, axes, angle), "ellipse { center: [" + num(c.x()) + ", " + num(c.y()) +
                                                                 "] semi_axes: [" + num(axes.x()) + ", " +
                                                                 num(axes.y()) + "] angle: " + num(angle) + " }"};
  }
  Shape box(const Eigen::Vector2d& c, const Eigen::Vector2d& size, double angle) {
    return {geometry::ObstacleSpec::rectangle(c, size, angle), "box { center: [" + num(c.x()) + ", " + num(c.y()) +
                                                                   "] size: [" + num(size.x()) + ", " + num(size.y()) +
                                                                   "] angle: " + num(angle) + " }"};
  }
  // Vertices on an ellipse at sorted random angles: convex by construction.
  Shape polygon(const Eigen::Vector2d& c, const Eigen::Vector2d& axes, double angle) {
    const int n = integer(3, 6);
    std::vector<double> angles;
    for (int i = 0; i < n; ++i) angles.push_back(2.0 * M_PI * (i + uniform(0.15, 0.85)) / n);
    std::vector<Eigen::Vector2d> vertices;
    const Eigen::Rotation2Dd rotation(angle);
    std::string text = "polygon {";
    for (double t : angles) {
      const Eigen::Vector2d v = c + rotation * Eigen::Vector2d(axes.x() * std::cos(t), axes.y() * std::sin(t));
      const Eigen::Vector2d rounded(std::stod(num(v.x())), std::stod(num(v.y())));
      vertices.push_back(rounded);
      text += " vertices { p: [" + num(rounded.x()) + ", " + num(rounded.y()) + "] }";
    }
    return {geometry::ObstacleSpec::convex_polygon(vertices), text + " }"};
  }
  Shape random_shape(WorldKind kind, const Eigen::Vector2d& c) {
    const double angle = uniform(0.0, M_PI);
    switch (kind) {
      case WorldKind::kCircles:
        return circle(c, uniform(0.3, 0.9));
      case WorldKind::kEllipses:
        return ellipse(c, {uniform(0.2, 0.5), uniform(0.6, 1.6)}, angle);
      case WorldKind::kBoxes:
        return box(c, {uniform(0.3, 0.8), uniform(1.0, 3.0)}, angle);
      case WorldKind::kPolygons:
        return polygon(c, {uniform(0.4, 1.0), uniform(0.8, 1.5)}, angle);
      case WorldKind::kDense:
      case WorldKind::kWalls: {
        const WorldKind kinds[] = {WorldKind::kCircles, WorldKind::kEllipses, WorldKind::kBoxes, WorldKind::kPolygons};
        return random_shape(kinds[integer(0, 3)], c);
      }
    }
    return circle(c, 0.5);
  }

  std::mt19937_64 random_;
};

bool far_enough(const Shape& s, const std::vector<Shape>& placed, double min_gap) {
  for (const auto& other : placed) {
    const Eigen::Vector3d a = geometry::support_point(s.spec, Eigen::Vector3d::Zero());
    const Eigen::Vector3d b = geometry::support_point(other.spec, Eigen::Vector3d::Zero());
    if ((a - b).norm() > 8.0) continue;  // no primitive here is 3.5 m across
    if (gap(s.spec, other.spec) < min_gap) return false;
  }
  return true;
}

}  // namespace

const char* world_kind_name(WorldKind kind) {
  switch (kind) {
    case WorldKind::kCircles:
      return "circles";
    case WorldKind::kEllipses:
      return "ellipses";
    case WorldKind::kBoxes:
      return "boxes";
    case WorldKind::kPolygons:
      return "polygons";
    case WorldKind::kDense:
      return "dense";
    case WorldKind::kWalls:
      return "walls";
  }
  return "?";
}

std::vector<WorldKind> all_world_kinds() {
  return {WorldKind::kCircles,  WorldKind::kEllipses, WorldKind::kBoxes,
          WorldKind::kPolygons, WorldKind::kDense,    WorldKind::kWalls};
}

bool parse_world_kind(const std::string& name, WorldKind* kind) {
  for (WorldKind k : all_world_kinds())
    if (name == world_kind_name(k)) {
      *kind = k;
      return true;
    }
  return false;
}

bool satisfies_assumption_6(WorldKind kind) { return kind != WorldKind::kWalls; }

ArrivalWorld generate_arrival_world(WorldKind kind, std::uint64_t seed, double sensing_radius) {
  const config::LoadedScenario defaults =
      config::parse_scenario("name: \"defaults\" mission { targets { time: 0 r: [0, 0] } duration: 1 }", "defaults");
  const double radius = defaults.vehicle.collision_radius;
  const double delta = defaults.governor.nf_static_margin;
  const double speed = defaults.vehicle.lateral_speed_max;
  const double width = 2.0 * (radius + delta);  // what a gap must leave for V_δ to pass through it
  Generator g(seed);
  for (int attempt = 0; attempt < 50; ++attempt) {
    std::vector<Shape> placed;
    if (kind == WorldKind::kWalls) {
      const int walls = g.integer(2, 3);
      for (int w = 0; w < walls; ++w) {
        for (int tries = 0; tries < 50; ++tries) {
          const Eigen::Vector2d start = g.point(1.5);
          const double heading = g.uniform(0.0, M_PI);
          const Eigen::Vector2d along(std::cos(heading), std::sin(heading));
          const int elements = g.integer(4, 6);
          std::vector<Shape> wall;
          double s = 0.0;
          for (int e = 0; e < elements; ++e) {
            const double size = g.uniform(0.35, 0.55);
            const Shape shape = g.integer(0, 1) == 0 ? g.circle(start + s * along, size)
                                                     : g.box(start + s * along, {2.0 * size, 2.0 * size}, heading);
            wall.push_back(shape);
            s += 2.0 * size + g.uniform(0.0, 0.6);  // a gap narrower than the vehicle's width with margins
          }
          if (std::all_of(wall.begin(), wall.end(),
                          [&](const Shape& x) { return far_enough(x, placed, width + kSpareGap); })) {
            placed.insert(placed.end(), wall.begin(), wall.end());
            break;
          }
        }
      }
    }
    const int singles = kind == WorldKind::kDense ? 22 : kind == WorldKind::kWalls ? 4 : 10;
    const double min_gap = width + (kind == WorldKind::kDense ? kDenseSpareGap : kSpareGap);
    for (int placed_singles = 0, tries = 0; placed_singles < singles && tries < 2000; ++tries) {
      const Shape shape = g.random_shape(kind, g.point(0.5));
      if (!far_enough(shape, placed, min_gap)) continue;
      placed.push_back(shape);
      ++placed_singles;
    }
    geometry::ObstacleMap map(radius);
    std::vector<geometry::ObstacleSpec> specs;
    for (const auto& s : placed) specs.push_back(s.spec);
    map.add_all(specs);
    const geometry::FreeSpaceGrid grid(map, Eigen::Vector2d::Constant(-kGridBorder),
                                       Eigen::Vector2d::Constant(kField + kGridBorder), kGridCell, delta);
    auto clear_point = [&](double clearance) {
      for (int tries = 0; tries < 500; ++tries) {
        const Eigen::Vector2d p = g.point(0.3);
        if (map.min_distance({p.x(), p.y(), 0.0}) >= clearance) return std::optional<Eigen::Vector2d>(p);
      }
      return std::optional<Eigen::Vector2d>();
    };
    const auto start = clear_point(delta + 0.3);
    if (!start) continue;
    std::vector<Eigen::Vector2d> targets;
    std::vector<double> lengths;
    Eigen::Vector2d from = *start;
    for (int t = 0, tries = 0; t < kTargets && tries < 200; ++tries) {
      const auto target = clear_point(delta + 0.05);
      if (!target) break;
      const auto length = grid.path_length(from, *target);
      if (!length || *length < kMinLeg) continue;
      targets.push_back(*target);
      lengths.push_back(*length);
      from = *target;
      ++t;
    }
    if (static_cast<int>(targets.size()) < kTargets) continue;

    ArrivalWorld world;
    world.kind = kind;
    world.seed = seed;
    world.sensing_radius = sensing_radius;
    world.name = std::string("arrival-") + world_kind_name(kind) +
                 (sensing_radius > 0.0 ? "-s" + num(sensing_radius).substr(0, 3) : "") + "-" + std::to_string(seed);
    world.shortest_path_m = lengths;
    std::ostringstream text;
    text << "# fgctl bench arrival: a world of kind '" << world_kind_name(kind) << "', seed " << seed << ".\n"
         << "# "
         << (satisfies_assumption_6(kind)
                 ? "Every gap between obstacles is wider than the vehicle with margins (Assumption 6)."
                 : "Rows of obstacles closer than the vehicle's width (not Assumption 6).")
         << "\n# Targets each reachable from the one before; shortest ways through the free space:";
    for (double l : lengths) text << " " << num(l).substr(0, num(l).size() - 2) << " m";
    text << ".\nname: \"" << world.name << "\"\nworld {\n  sensing_radius: " << num(sensing_radius) << "\n";
    for (std::size_t i = 0; i < placed.size(); ++i)
      text << "  obstacles { name: \"o" << i + 1 << "\" " << placed[i].text << " }\n";
    text << "}\nvehicle { initial_state: [" << num(start->x()) << ", " << num(start->y())
         << ", 0, 0, 0, 0] }\nmission {\n"
         << "  targets { time: 0 r: [" << num(start->x()) << ", " << num(start->y()) << "] }\n";
    double time = 0.5;
    for (std::size_t i = 0; i < targets.size(); ++i) {
      text << "  targets { time: " << num(time) << " r: [" << num(targets[i].x()) << ", " << num(targets[i].y())
           << "] }\n";
      time += kSettleSeconds + 3.0 * lengths[i] / speed;
    }
    text << "  duration: " << num(time) << "\n}\n";
    world.text = text.str();
    return world;
  }
  throw std::runtime_error(std::string("arrival world generator: no world of kind ") + world_kind_name(kind) +
                           " for seed " + std::to_string(seed));
}

}  // namespace fg::fgctl
