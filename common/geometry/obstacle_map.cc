#include "common/geometry/obstacle_map.h"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/ellipsoid.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace fg::geometry {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kQuaternionTolerance = 1e-6;
constexpr double kRelativeTolerance = 1e-9;  // of the polytope's size, for planarity and convexity
constexpr int kMaxGridCellsPerAxis = 512;
// GJK/MPR stopping tolerance: at FCL's default 1e-6 the GJK witness direction on an ellipsoid is
// off by ~4e-3 and the MPR depth jumps; 1e-11 gives ~1e-5 and a continuous depth at the same cost.
constexpr double kFclTolerance = 1e-11;
// FCL's own GJK (GST_INDEP) for the unsigned distances; on point-ellipsoid queries it was exact to
// 5e-10 where libccd's GJK erred by 1e-7 (and libccd's GJK is unusable on polytopes, see Impl).
constexpr fcl::GJKSolverType kUnsignedSolver = fcl::GST_INDEP;

std::string str(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os << '(' << v.x() << ", " << v.y() << ", " << v.z() << ')';
  return os.str();
}

[[noreturn]] void fail(ShapeKind kind, const std::string& what) {
  throw std::invalid_argument(std::string("ObstacleSpec (") + shape_kind_name(kind) + "): " + what);
}

bool is_planar_polygon(const ObstacleSpec& spec) {
  return std::all_of(spec.vertices.begin(), spec.vertices.end(), [](const Eigen::Vector3d& v) { return v.z() == 0.0; });
}

double max_extent(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).maxCoeff();
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// +1 if the polygon's vertices are in counter-clockwise order, -1 if clockwise.
double orientation(const std::vector<Eigen::Vector3d>& v) {
  double twice_area = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto& a = v[i];
    const auto& b = v[(i + 1) % v.size()];
    twice_area += a.x() * b.y() - b.x() * a.y();
  }
  return twice_area >= 0.0 ? 1.0 : -1.0;
}

// Every other vertex strictly on the inner side of every edge: rejects reflex, collinear, repeated
// and self-intersecting (star) vertex lists.
void validate_polygon(const ObstacleSpec& spec) {
  const auto& v = spec.vertices;
  const std::size_t n = v.size();
  if (n < 3) fail(spec.kind, "a planar polygon needs at least 3 vertices, got " + std::to_string(n));
  const double scale = max_extent(v);
  if (!(scale > 0.0)) fail(spec.kind, "polygon vertices all coincide");
  const double sign = orientation(v);
  const double tolerance = kRelativeTolerance * scale * scale;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = v[i].head<2>();
    const Eigen::Vector2d edge = v[(i + 1) % n].head<2>() - a;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i || j == (i + 1) % n) continue;
      if (sign * cross2(edge, v[j].head<2>() - a) <= tolerance)
        fail(spec.kind, "polygon is not strictly convex (vertex " + std::to_string(j) + " is not inside edge " +
                            std::to_string(i) + "-" + std::to_string((i + 1) % n) +
                            "; vertices must be listed in order, without repeats or collinear triples)");
    }
  }
}

void validate_polytope(const ObstacleSpec& spec) {
  const auto& v = spec.vertices;
  const int n = static_cast<int>(v.size());
  if (n < 4) fail(spec.kind, "a 3D polytope needs at least 4 vertices, got " + std::to_string(n));
  if (n > kMaxPolytopeVertices)
    fail(spec.kind, "at most " + std::to_string(kMaxPolytopeVertices) + " vertices, got " + std::to_string(n));
  const double scale = max_extent(v);
  const double tolerance = kRelativeTolerance * scale;
  // Full-dimensional iff some vertex lies off the plane of some non-degenerate triangle.
  for (int i = 1; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const Eigen::Vector3d normal = (v[i] - v[0]).cross(v[j] - v[0]);
      if (normal.norm() <= tolerance * scale) continue;
      const Eigen::Vector3d unit = normal.normalized();
      for (const auto& p : v)
        if (std::abs(unit.dot(p - v[0])) > tolerance) return;
    }
  fail(spec.kind, "3D polytope vertices are coplanar (a planar polygon must have every z = 0)");
}

// A convex polytope's boundary: faces as vertex indices, counter-clockwise seen from outside.
struct Hull {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::vector<std::size_t>> faces;
};

struct Plane {
  Eigen::Vector3d normal;  // outward, unit
  double offset;           // normal . x <= offset inside
};

// Convex hull of a small point set by plane enumeration: a triple spans a face plane when no point
// lies beyond it; each face is the 2D hull of the points on its plane.
Hull convex_hull(const std::vector<Eigen::Vector3d>& points) {
  const double scale = max_extent(points);
  const double tolerance = kRelativeTolerance * scale;
  const double area_tolerance = tolerance * scale;
  const int n = static_cast<int>(points.size());
  std::vector<Plane> planes;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k) {
        Eigen::Vector3d normal = (points[j] - points[i]).cross(points[k] - points[i]);
        const double length = normal.norm();
        if (length <= area_tolerance) continue;  // collinear triple
        normal /= length;
        double lowest = kInf, highest = -kInf;
        for (const auto& p : points) {
          const double s = normal.dot(p - points[i]);
          lowest = std::min(lowest, s);
          highest = std::max(highest, s);
        }
        if (highest > tolerance && lowest < -tolerance) continue;  // points on both sides
        if (highest > tolerance) normal = -normal;
        const Plane plane{normal, normal.dot(points[i])};
        const bool known = std::any_of(planes.begin(), planes.end(), [&](const Plane& q) {
          return q.normal.dot(plane.normal) > 1.0 - 1e-9 && std::abs(q.offset - plane.offset) <= tolerance;
        });
        if (!known) planes.push_back(plane);
      }

  std::vector<int> hull_index(points.size(), -1);
  Hull hull;
  for (const auto& plane : planes) {
    const Eigen::Vector3d u = plane.normal.unitOrthogonal();
    const Eigen::Vector3d w = plane.normal.cross(u);  // (u, w, normal) right-handed
    std::vector<std::pair<Eigen::Vector2d, int>> on_plane;
    for (int i = 0; i < n; ++i)
      if (std::abs(plane.normal.dot(points[i]) - plane.offset) <= tolerance)
        on_plane.push_back({{u.dot(points[i]), w.dot(points[i])}, i});
    std::sort(on_plane.begin(), on_plane.end(), [](const auto& a, const auto& b) {
      return a.first.x() < b.first.x() || (a.first.x() == b.first.x() && a.first.y() < b.first.y());
    });
    // Andrew's monotone chain, counter-clockwise in (u, w), dropping collinear points.
    std::vector<std::pair<Eigen::Vector2d, int>> chain(2 * on_plane.size());
    std::size_t size = 0;
    auto turns_left = [&](const Eigen::Vector2d& c) {
      return cross2(chain[size - 1].first - chain[size - 2].first, c - chain[size - 2].first) > area_tolerance;
    };
    for (const auto& q : on_plane) {
      while (size >= 2 && !turns_left(q.first)) --size;
      chain[size++] = q;
    }
    const std::size_t lower = size + 1;
    for (auto it = on_plane.rbegin() + 1; it != on_plane.rend(); ++it) {
      while (size >= lower && !turns_left(it->first)) --size;
      chain[size++] = *it;
    }
    --size;  // the last point repeats the first
    if (size < 3) continue;
    std::vector<std::size_t>& face = hull.faces.emplace_back();
    for (std::size_t c = 0; c < size; ++c) {
      int& index = hull_index[static_cast<std::size_t>(chain[c].second)];
      if (index < 0) {
        index = static_cast<int>(hull.vertices.size());
        hull.vertices.push_back(points[static_cast<std::size_t>(chain[c].second)]);
      }
      face.push_back(static_cast<std::size_t>(index));
    }
  }
  return hull;
}

// A prism over a convex polygon of the plane z = 0, |z| <= half_height.
Hull prism(const std::vector<Eigen::Vector3d>& polygon, double half_height) {
  std::vector<Eigen::Vector3d> ring = polygon;
  if (orientation(ring) < 0.0) std::reverse(ring.begin(), ring.end());
  const std::size_t n = ring.size();
  Hull hull;
  for (const auto& v : ring) hull.vertices.emplace_back(v.x(), v.y(), -half_height);
  for (const auto& v : ring) hull.vertices.emplace_back(v.x(), v.y(), half_height);
  std::vector<std::size_t>& top = hull.faces.emplace_back();
  for (std::size_t i = 0; i < n; ++i) top.push_back(n + i);
  std::vector<std::size_t>& bottom = hull.faces.emplace_back();
  for (std::size_t i = n; i-- > 0;) bottom.push_back(i);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t next = (i + 1) % n;
    hull.faces.push_back({i, next, n + next, n + i});
  }
  return hull;
}

// Signed distance from p to an axis-aligned box (centre, half sides).
double box_signed_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& center, const Eigen::Vector3d& half) {
  const Eigen::Vector3d q = (p - center).cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

}  // namespace

const char* shape_kind_name(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kSphere:
      return "sphere";
    case ShapeKind::kEllipsoid:
      return "ellipsoid";
    case ShapeKind::kBox:
      return "box";
    case ShapeKind::kConvexPolytope:
      return "convex polytope";
  }
  return "unknown";
}

ObstacleSpec ObstacleSpec::circle(const Eigen::Vector2d& center, double radius) {
  ObstacleSpec spec;
  spec.kind = ShapeKind::kSphere;
  spec.center << center, 0.0;
  spec.radius = radius;
  return spec;
}

ObstacleSpec ObstacleSpec::ellipse(const Eigen::Vector2d& center, const Eigen::Vector2d& semi_axes, double angle) {
  ObstacleSpec spec;
  spec.kind = ShapeKind::kEllipsoid;
  spec.center << center, 0.0;
  spec.extent << semi_axes, semi_axes.maxCoeff();
  spec.orientation = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ());
  return spec;
}

ObstacleSpec ObstacleSpec::rectangle(const Eigen::Vector2d& center, const Eigen::Vector2d& size, double angle) {
  ObstacleSpec spec;
  spec.kind = ShapeKind::kBox;
  spec.center << center, 0.0;
  spec.extent << size, 2.0 * size.maxCoeff();
  spec.orientation = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ());
  return spec;
}

ObstacleSpec ObstacleSpec::convex_polygon(const std::vector<Eigen::Vector2d>& vertices) {
  ObstacleSpec spec;
  spec.kind = ShapeKind::kConvexPolytope;
  for (const auto& v : vertices) spec.vertices.emplace_back(v.x(), v.y(), 0.0);
  if (!vertices.empty()) {
    for (const auto& v : spec.vertices) spec.center += v;
    spec.center /= static_cast<double>(vertices.size());
  }
  return spec;
}

void validate(const ObstacleSpec& spec) {
  if (!spec.center.allFinite()) fail(spec.kind, "centre is not finite: " + str(spec.center));
  switch (spec.kind) {
    case ShapeKind::kSphere:
      if (!(std::isfinite(spec.radius) && spec.radius > 0.0))
        fail(spec.kind, "radius must be finite and > 0, got " + std::to_string(spec.radius));
      return;
    case ShapeKind::kEllipsoid:
    case ShapeKind::kBox: {
      if (!(spec.extent.allFinite() && spec.extent.minCoeff() > 0.0))
        fail(spec.kind, std::string(spec.kind == ShapeKind::kBox ? "side lengths" : "semi-axes") +
                            " must be finite and > 0, got " + str(spec.extent));
      const auto& q = spec.orientation.coeffs();
      if (!(q.allFinite() && std::abs(q.norm() - 1.0) <= kQuaternionTolerance))
        fail(spec.kind, "orientation must be a unit quaternion, got norm " + std::to_string(q.norm()));
      return;
    }
    case ShapeKind::kConvexPolytope:
      for (const auto& v : spec.vertices)
        if (!v.allFinite()) fail(spec.kind, "vertex is not finite: " + str(v));
      if (is_planar_polygon(spec)) validate_polygon(spec);
      else validate_polytope(spec);
      return;
  }
  throw std::invalid_argument("ObstacleSpec: unknown shape kind");
}

// ---------------------------------------------------------------------------------------------------

struct ObstacleMap::Impl {
  // FCL pitfalls that shape the narrowphase (FCL 0.7.0 as packaged by Debian, asserts enabled):
  // - signed distance (libccd EPA) takes ms, or does not return, on curved shapes (a point near a
  //   sphere's centre); on polytopes it aborts on an assertion when the point sits on a vertex, or
  //   throws FailedAtThisConfiguration; GST_INDEP's EPA contacts are wrong by O(1);
  // - GJK between a point and fcl::Convex is wrong for ~1 % (GST_INDEP) to 30 % (libccd: it stops
  //   when a new support point is as far away as the last, as in any symmetric polytope) of queries.
  // So spheres and boxes use FCL's closed forms (distance and contact), ellipsoids GJK outside and
  // FCL's MPR contact inside (the distance to the tangent plane where the ray from the centre
  // through p leaves: >= the depth), and polytopes are an FCL triangle mesh (closed-form
  // point-triangle distances) outside and their face planes inside (exact for a convex polytope).
  struct Obstacle {
    ObstacleSpec spec;
    std::shared_ptr<const fcl::CollisionGeometryd> geometry;  // immutable, shared between copies
    fcl::Transform3d pose = fcl::Transform3d::Identity();     // its origin is inside the obstacle
    std::vector<Plane> faces;                                 // polytopes only (world frame)
    bool mirror_symmetric_in_z = false;  // a planar primitive: gradients at z = 0 stay in the plane
  };
  // Broadphase data of one obstacle: cheap lower bounds on its signed distance and its grid cells.
  struct Bound {
    Eigen::Vector3d sphere_center;
    double sphere_radius;
    Eigen::Vector3d box_center, box_half;  // world axis-aligned bounding box
    bool sphere_is_exact;                  // a sphere obstacle: the box adds nothing
    int i_lo, i_hi, j_lo, j_hi;            // grid cells overlapped by the box (x, y)
  };
  // A uniform grid over x-y with the obstacles listed per cell (cells stored contiguously).
  struct Grid {
    Eigen::Vector2d origin = Eigen::Vector2d::Zero();
    double cell = 1.0;
    int nx = 0, ny = 0;
    std::vector<int> cell_start;  // size nx * ny + 1
    std::vector<int> entries;
  };
  double vehicle_radius;
  // FCL measures from the vehicle's centre (a zero-radius sphere); the ball's signed distance is
  // that minus R, exactly, for convex obstacles. FCL's unsigned path then covers every overlap
  // shallower than R, where an R-sphere would need the penetration path.
  std::shared_ptr<const fcl::Sphered> vehicle_centre = std::make_shared<fcl::Sphered>(0.0);
  std::uint64_t version = 1;
  std::vector<Obstacle> obstacles;
  std::vector<Bound> bounds;
  Grid grid;

  explicit Impl(double radius) : vehicle_radius(radius) {}

  const Obstacle& at(int index) const {
    if (index < 0 || index >= static_cast<int>(obstacles.size()))
      throw std::out_of_range("ObstacleMap: no obstacle " + std::to_string(index) + " (size " +
                              std::to_string(obstacles.size()) + ")");
    return obstacles[static_cast<std::size_t>(index)];
  }

  static void check_position(const Eigen::Vector3d& p) {
    if (!p.allFinite()) throw std::invalid_argument("ObstacleMap: vehicle position is not finite: " + str(p));
  }

  void add(const ObstacleSpec& spec);
  void rebuild_grid();
  double lower_bound(int index, const Eigen::Vector3d& p) const;
  DistanceQuery exact(int index, const Eigen::Vector3d& p) const;
  template <class Visitor>
  void search(const Eigen::Vector3d& p, Visitor& visitor) const;
};

void ObstacleMap::Impl::add(const ObstacleSpec& spec) {
  Obstacle obstacle;
  obstacle.spec = spec;
  Bound bound;
  bound.sphere_is_exact = spec.kind == ShapeKind::kSphere;
  const Eigen::Vector3d& c = spec.center;
  switch (spec.kind) {
    case ShapeKind::kSphere:
      obstacle.geometry = std::make_shared<fcl::Sphered>(spec.radius);
      obstacle.pose.translation() = c;
      obstacle.mirror_symmetric_in_z = c.z() == 0.0;
      bound.sphere_center = c;
      bound.sphere_radius = spec.radius;
      bound.box_half.setConstant(spec.radius);
      break;
    case ShapeKind::kEllipsoid:
    case ShapeKind::kBox: {
      obstacle.spec.orientation.normalize();
      const Eigen::Matrix3d rotation = obstacle.spec.orientation.toRotationMatrix();
      obstacle.pose.linear() = rotation;
      obstacle.pose.translation() = c;
      obstacle.mirror_symmetric_in_z = c.z() == 0.0 && std::abs(rotation(2, 2)) == 1.0;
      bound.sphere_center = c;
      if (spec.kind == ShapeKind::kEllipsoid) {
        obstacle.geometry = std::make_shared<fcl::Ellipsoidd>(spec.extent);
        bound.sphere_radius = spec.extent.maxCoeff();
        // Support of the ellipsoid along each world axis: |diag(a) R^T e_i|.
        bound.box_half = (rotation * spec.extent.asDiagonal()).rowwise().norm();
      } else {
        obstacle.geometry = std::make_shared<fcl::Boxd>(spec.extent);
        bound.sphere_radius = 0.5 * spec.extent.norm();
        bound.box_half = 0.5 * rotation.cwiseAbs() * spec.extent;
      }
      break;
    }
    case ShapeKind::kConvexPolytope: {
      const bool planar = is_planar_polygon(spec);
      // The prism's half height exceeds the polygon's inradius: escaping through the caps is never
      // shorter than through the sides, so distances at z = 0 are those of the polygon.
      Hull hull = planar ? prism(spec.vertices, max_extent(spec.vertices)) : convex_hull(spec.vertices);
      Eigen::Vector3d lo = hull.vertices.front(), hi = hull.vertices.front(), mean = Eigen::Vector3d::Zero();
      for (const auto& v : hull.vertices) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
        mean += v;
      }
      mean /= static_cast<double>(hull.vertices.size());
      // Face planes (world) and the faces fanned into triangles.
      std::vector<fcl::Triangle> triangles;
      for (const auto& face : hull.faces) {
        Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // Newell's normal: outward
        for (std::size_t k = 0; k < face.size(); ++k)
          normal += hull.vertices[face[k]].cross(hull.vertices[face[(k + 1) % face.size()]]);
        normal.normalize();
        obstacle.faces.push_back({normal, normal.dot(hull.vertices[face[0]])});
        for (std::size_t k = 1; k + 1 < face.size(); ++k) triangles.emplace_back(face[0], face[k], face[k + 1]);
      }
      double radius = 0.0;
      for (auto& v : hull.vertices) {
        radius = std::max(radius, (v - mean).norm());
        v -= mean;  // the mesh in the obstacle frame, placed at the mean by the pose
      }
      auto mesh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      mesh->beginModel();
      mesh->addSubModel(hull.vertices, triangles);
      mesh->endModel();
      obstacle.geometry = std::move(mesh);
      obstacle.pose.translation() = mean;
      obstacle.mirror_symmetric_in_z = planar;
      bound.sphere_center = mean;
      bound.sphere_radius = radius;
      bound.box_center = 0.5 * (lo + hi);
      bound.box_half = 0.5 * (hi - lo);
      break;
    }
  }
  if (spec.kind != ShapeKind::kConvexPolytope) bound.box_center = c;
  obstacles.push_back(std::move(obstacle));
  bounds.push_back(bound);
}

// Cell size max(mean obstacle size, half the mean spacing of obstacles): a few cells per obstacle,
// a few obstacles per ring of cells (tuned on instruction counts). Rebuilt after every change (O(n)).
void ObstacleMap::Impl::rebuild_grid() {
  grid = Grid{};
  if (bounds.empty()) return;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(kInf), hi = Eigen::Vector2d::Constant(-kInf);
  double mean_size = 0.0;
  for (const auto& b : bounds) {
    lo = lo.cwiseMin((b.box_center - b.box_half).head<2>());
    hi = hi.cwiseMax((b.box_center + b.box_half).head<2>());
    mean_size += 2.0 * b.box_half.head<2>().maxCoeff();
  }
  mean_size /= static_cast<double>(bounds.size());
  const Eigen::Vector2d span = hi - lo;
  const double spacing = std::sqrt(span.x() * span.y() / static_cast<double>(bounds.size()));
  grid.cell = std::max({mean_size, 0.5 * spacing, span.maxCoeff() / kMaxGridCellsPerAxis});
  grid.origin = lo;
  grid.nx = std::max(1, static_cast<int>(std::ceil(span.x() / grid.cell)));
  grid.ny = std::max(1, static_cast<int>(std::ceil(span.y() / grid.cell)));
  auto cell_of = [&](double coordinate, double origin, int count) {
    return std::clamp(static_cast<int>(std::floor((coordinate - origin) / grid.cell)), 0, count - 1);
  };
  for (auto& b : bounds) {
    const Eigen::Vector3d blo = b.box_center - b.box_half, bhi = b.box_center + b.box_half;
    b.i_lo = cell_of(blo.x(), lo.x(), grid.nx);
    b.i_hi = cell_of(bhi.x(), lo.x(), grid.nx);
    b.j_lo = cell_of(blo.y(), lo.y(), grid.ny);
    b.j_hi = cell_of(bhi.y(), lo.y(), grid.ny);
  }
  // Counting sort of (cell, obstacle) pairs.
  grid.cell_start.assign(static_cast<std::size_t>(grid.nx * grid.ny + 1), 0);
  for (const auto& b : bounds)
    for (int j = b.j_lo; j <= b.j_hi; ++j)
      for (int i = b.i_lo; i <= b.i_hi; ++i) ++grid.cell_start[static_cast<std::size_t>(j * grid.nx + i + 1)];
  for (std::size_t k = 1; k < grid.cell_start.size(); ++k) grid.cell_start[k] += grid.cell_start[k - 1];
  grid.entries.resize(static_cast<std::size_t>(grid.cell_start.back()));
  std::vector<int> fill(grid.cell_start.begin(), grid.cell_start.end() - 1);
  for (int index = 0; index < static_cast<int>(bounds.size()); ++index) {
    const Bound& b = bounds[static_cast<std::size_t>(index)];
    for (int j = b.j_lo; j <= b.j_hi; ++j)
      for (int i = b.i_lo; i <= b.i_hi; ++i)
        grid.entries[static_cast<std::size_t>(fill[static_cast<std::size_t>(j * grid.nx + i)]++)] = index;
  }
}

// Signed distance is monotone under inclusion, so both bounding volumes give lower bounds.
double ObstacleMap::Impl::lower_bound(int index, const Eigen::Vector3d& p) const {
  const Bound& b = bounds[static_cast<std::size_t>(index)];
  const double sphere = (p - b.sphere_center).norm() - b.sphere_radius;
  if (b.sphere_is_exact) return sphere - vehicle_radius;
  return std::max(sphere, box_signed_distance(p, b.box_center, b.box_half)) - vehicle_radius;
}

DistanceQuery ObstacleMap::Impl::exact(int index, const Eigen::Vector3d& p) const {
  const Obstacle& obstacle = obstacles[static_cast<std::size_t>(index)];
  fcl::Transform3d centre_pose = fcl::Transform3d::Identity();
  centre_pose.translation() = p;
  DistanceQuery query;
  query.obstacle = index;
  double centre_distance = 0.0;
  Eigen::Vector3d escape = Eigen::Vector3d::Zero();  // direction of steepest ascent, not normalised
  const fcl::DistanceRequestd request(true, false, 0.0, 0.0, kFclTolerance, kUnsignedSolver);
  fcl::DistanceResultd result;
  if (!obstacle.faces.empty()) {
    const Plane* nearest = &obstacle.faces.front();
    for (const Plane& face : obstacle.faces)
      if (face.normal.dot(p) - face.offset > nearest->normal.dot(p) - nearest->offset) nearest = &face;
    const double outside = nearest->normal.dot(p) - nearest->offset;
    if (outside > 0.0) {
      fcl::distance(obstacle.geometry.get(), obstacle.pose, vehicle_centre.get(), centre_pose, request, result);
      centre_distance = std::max(result.min_distance, 0.0);  // -1 if p lies on a triangle
      // FCL 0.7, mesh-shape pairs: nearest_points[0] is on the mesh, in the mesh's own frame,
      // whatever the argument order (shape-shape pairs report world points).
      query.obstacle_point = obstacle.pose * result.nearest_points[0];
      escape = p - query.obstacle_point;
    } else {
      centre_distance = outside;
      escape = nearest->normal;
      query.obstacle_point = p - outside * nearest->normal;
    }
  } else {
    fcl::distance(vehicle_centre.get(), centre_pose, obstacle.geometry.get(), obstacle.pose, request, result);
    if (result.min_distance > 0.0) {
      centre_distance = result.min_distance;
      query.obstacle_point = result.nearest_points[1];  // FCL 0.7: world frame
      escape = p - query.obstacle_point;
    } else {
      const fcl::CollisionRequestd contact_request(1, true, 1, false, true, fcl::GST_LIBCCD, kFclTolerance);
      fcl::CollisionResultd contact;
      fcl::collide(vehicle_centre.get(), centre_pose, obstacle.geometry.get(), obstacle.pose, contact_request, contact);
      query.obstacle_point = p;  // on the boundary unless a contact says otherwise
      if (contact.numContacts() > 0) {
        const fcl::Contactd& c = contact.getContact(0);
        centre_distance = -c.penetration_depth;
        escape = -c.normal;  // FCL's normal points from the vehicle into the obstacle
        query.obstacle_point = p - c.penetration_depth * c.normal;
      }
    }
  }
  query.distance = centre_distance - vehicle_radius;
  if (obstacle.mirror_symmetric_in_z && p.z() == 0.0) {
    escape.z() = 0.0;
    query.obstacle_point.z() = 0.0;
  }
  const double length = escape.norm();
  if (length > 1e-12 * (1.0 + p.norm())) {
    query.gradient = escape / length;
    return query;
  }
  // Degenerate (the centre on the boundary, or at a sphere's centre where FCL's normal is zero):
  // any unit vector is a valid subgradient; take the one pointing away from the obstacle's origin.
  escape = p - obstacle.pose.translation();
  if (obstacle.mirror_symmetric_in_z && p.z() == 0.0) escape.z() = 0.0;
  query.gradient = escape.norm() > 0.0 ? escape.normalized() : Eigen::Vector3d::UnitX();
  query.obstacle_point = p - centre_distance * query.gradient;
  return query;
}

// Visits the obstacles in rings of grid cells around p's cell, each obstacle once, while
// visitor.more(b) holds, where b bounds from below the signed distance of every unvisited obstacle.
// Per ring: visitor.offer(index, lower_bound) for each new obstacle, then visitor.end_ring().
template <class Visitor>
void ObstacleMap::Impl::search(const Eigen::Vector3d& p, Visitor& visitor) const {
  if (bounds.empty()) return;
  const Grid& g = grid;
  const double h = g.cell;
  const Eigen::Vector2d local = p.head<2>() - g.origin;
  const int ci = static_cast<int>(std::clamp(std::floor(local.x() / h), 0.0, g.nx - 1.0));
  const int cj = static_cast<int>(std::clamp(std::floor(local.y() / h), 0.0, g.ny - 1.0));
  for (int k = 0;; ++k) {
    if (k > 0) {
      // The cells outside the block |i - ci|, |j - cj| < k form up to four strips of the grid, one
      // beyond each wall of the block; `beyond` is the distance from p to the nearest strip.
      const double x_end = g.nx * h, y_end = g.ny * h;
      const auto to_strip = [&](double x_lo, double x_hi, double y_lo, double y_hi) {
        const double dx = std::max({x_lo - local.x(), local.x() - x_hi, 0.0});
        const double dy = std::max({y_lo - local.y(), local.y() - y_hi, 0.0});
        return std::sqrt(dx * dx + dy * dy);
      };
      double beyond = kInf;
      if (ci + k < g.nx) beyond = std::min(beyond, to_strip((ci + k) * h, x_end, 0.0, y_end));
      if (ci - k >= 0) beyond = std::min(beyond, to_strip(0.0, (ci - k + 1) * h, 0.0, y_end));
      if (cj + k < g.ny) beyond = std::min(beyond, to_strip(0.0, x_end, (cj + k) * h, y_end));
      if (cj - k >= 0) beyond = std::min(beyond, to_strip(0.0, x_end, 0.0, (cj - k + 1) * h));
      if (beyond == kInf || !visitor.more(beyond - vehicle_radius)) return;
    }
    const int j_begin = std::max(cj - k, 0), j_end = std::min(cj + k, g.ny - 1);
    for (int j = j_begin; j <= j_end; ++j) {
      const bool full_row = j == cj - k || j == cj + k;
      const int i_begin = std::max(ci - k, 0), i_end = std::min(ci + k, g.nx - 1);
      const int i_step = full_row ? 1 : 2 * k;
      for (int i = full_row ? i_begin : ci - k; i <= i_end; i += i_step) {
        if (i < 0) continue;
        const int cell = j * g.nx + i;
        for (int e = g.cell_start[static_cast<std::size_t>(cell)]; e < g.cell_start[static_cast<std::size_t>(cell) + 1];
             ++e) {
          const int index = g.entries[static_cast<std::size_t>(e)];
          const Bound& b = bounds[static_cast<std::size_t>(index)];
          // Seen in an earlier ring if its cells meet the inner block; in this ring, take it only at
          // the lowest corner of its cells in the ring.
          const bool seen = k > 0 && b.i_hi > ci - k && b.i_lo < ci + k && b.j_hi > cj - k && b.j_lo < cj + k;
          if (seen || i != std::max(b.i_lo, ci - k) || j != std::max(b.j_lo, cj - k)) continue;
          visitor.offer(index, lower_bound(index, p));
        }
      }
    }
    visitor.end_ring();
  }
}

namespace {

// Best-first narrowphase: candidates of a ring are evaluated in increasing lower-bound order, and
// only while their bound beats the best exact distance so far. Fixed-size buffer (no allocation).
template <class Evaluate>
struct NearestVisitor {
  struct Candidate {
    double lower_bound;
    int index;
  };
  Evaluate evaluate;  // index -> DistanceQuery
  DistanceQuery best;
  std::array<Candidate, 32> buffer{};
  std::size_t count = 0;

  explicit NearestVisitor(Evaluate e) : evaluate(std::move(e)) {
    best.distance = kInf;
    best.obstacle = -1;
  }
  bool more(double lower_bound) const { return lower_bound < best.distance; }
  void offer(int index, double lower_bound) {
    if (lower_bound >= best.distance) return;
    if (count == buffer.size()) end_ring();
    buffer[count++] = {lower_bound, index};
  }
  void end_ring() {
    std::sort(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(count),
              [](const Candidate& a, const Candidate& b) { return a.lower_bound < b.lower_bound; });
    for (std::size_t c = 0; c < count && buffer[c].lower_bound < best.distance; ++c) {
      DistanceQuery q = evaluate(buffer[c].index);
      if (q.distance < best.distance) best = q;
    }
    count = 0;
  }
};

}  // namespace

// ---------------------------------------------------------------------------------------------------

ObstacleMap::ObstacleMap(double vehicle_radius) {
  if (!(std::isfinite(vehicle_radius) && vehicle_radius > 0.0))
    throw std::invalid_argument("ObstacleMap: vehicle radius must be finite and > 0, got " +
                                std::to_string(vehicle_radius));
  impl_ = std::make_unique<Impl>(vehicle_radius);
}
ObstacleMap::~ObstacleMap() = default;
ObstacleMap::ObstacleMap(const ObstacleMap& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
ObstacleMap& ObstacleMap::operator=(const ObstacleMap& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}
ObstacleMap::ObstacleMap(ObstacleMap&&) noexcept = default;
ObstacleMap& ObstacleMap::operator=(ObstacleMap&&) noexcept = default;

int ObstacleMap::add(const ObstacleSpec& spec) {
  validate(spec);
  impl_->add(spec);
  impl_->rebuild_grid();
  ++impl_->version;
  return size() - 1;
}

void ObstacleMap::add_all(const std::vector<ObstacleSpec>& specs) {
  for (std::size_t i = 0; i < specs.size(); ++i) {
    try {
      validate(specs[i]);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("obstacle " + std::to_string(i) + ": " + e.what());
    }
  }
  impl_->obstacles.reserve(impl_->obstacles.size() + specs.size());
  impl_->bounds.reserve(impl_->bounds.size() + specs.size());
  for (const auto& spec : specs) impl_->add(spec);
  impl_->rebuild_grid();
  ++impl_->version;
}

void ObstacleMap::clear() {
  impl_->obstacles.clear();
  impl_->bounds.clear();
  impl_->rebuild_grid();
  ++impl_->version;
}

std::uint64_t ObstacleMap::version() const { return impl_->version; }
int ObstacleMap::size() const { return static_cast<int>(impl_->obstacles.size()); }
double ObstacleMap::vehicle_radius() const { return impl_->vehicle_radius; }
const ObstacleSpec& ObstacleMap::spec(int index) const { return impl_->at(index).spec; }

DistanceQuery ObstacleMap::distance(int index, const Eigen::Vector3d& vehicle_position) const {
  impl_->at(index);
  Impl::check_position(vehicle_position);
  return impl_->exact(index, vehicle_position);
}

DistanceQuery ObstacleMap::nearest(const Eigen::Vector3d& vehicle_position) const {
  Impl::check_position(vehicle_position);
  NearestVisitor visitor([&](int index) { return impl_->exact(index, vehicle_position); });
  impl_->search(vehicle_position, visitor);
  return visitor.best;
}

double ObstacleMap::min_distance(const Eigen::Vector3d& vehicle_position) const {
  return nearest(vehicle_position).distance;
}

void ObstacleMap::within(const Eigen::Vector3d& vehicle_position, double cutoff,
                         std::vector<DistanceQuery>& out) const {
  Impl::check_position(vehicle_position);
  out.clear();
  struct WithinVisitor {
    const Impl& map;
    const Eigen::Vector3d& p;
    double cutoff;
    std::vector<DistanceQuery>& out;
    bool more(double lower_bound) const { return lower_bound <= cutoff; }
    void offer(int index, double lower_bound) {
      if (lower_bound > cutoff) return;
      DistanceQuery q = map.exact(index, p);
      if (q.distance <= cutoff) out.push_back(q);
    }
    void end_ring() {}
  } visitor{*impl_, vehicle_position, cutoff, out};
  impl_->search(vehicle_position, visitor);
  std::sort(out.begin(), out.end(), [](const DistanceQuery& a, const DistanceQuery& b) {
    return a.distance < b.distance || (a.distance == b.distance && a.obstacle < b.obstacle);
  });
}

}  // namespace fg::geometry
