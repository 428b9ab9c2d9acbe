#pragma once
// Obstacle map of convex primitives held as FCL objects, with signed-distance queries against the
// vehicle's collision shape (a sphere of radius R_UAV, eq. (27)).
//
// Coordinates are 3D. A planar world (the planar quadrotor of (26)) lives in the plane z = 0 of
// this frame: its primitives are the 3D shapes whose section with that plane is the 2D primitive
// (circle -> sphere, ellipse -> ellipsoid, rectangle -> box, convex polygon -> convex prism), and
// distances between points of the plane are those of the 2D primitives.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace fg::geometry {

enum class ShapeKind { kSphere, kEllipsoid, kBox, kConvexPolytope };

// The hull of 3D polytope vertices is built by plane enumeration (O(n^4)): small polytopes only.
inline constexpr int kMaxPolytopeVertices = 64;

const char* shape_kind_name(ShapeKind kind);

// A plain description of one convex primitive (what the scenario file and the DDS map carry).
struct ObstacleSpec {
  ShapeKind kind = ShapeKind::kSphere;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  // kSphere: radius; kEllipsoid: semi-axes (a, b, c); kBox: full side lengths; unused otherwise.
  double radius = 0.0;
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();
  // Orientation of the primitive's body frame in the world (kEllipsoid, kBox).
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  // kConvexPolytope: vertices in world coordinates. If every z is 0 they are a planar polygon, in
  // order (either orientation), strictly convex, extruded to a prism |z| <= its largest xy extent;
  // otherwise 4..kMaxPolytopeVertices 3D points whose convex hull is the obstacle.
  std::vector<Eigen::Vector3d> vertices;

  // Planar (z = 0) primitives; angle in radians about +z. An ellipse's third semi-axis and a
  // rectangle's z side are max(a, b) and 2 max(w, h), so that distances at z = 0 are planar ones.
  static ObstacleSpec circle(const Eigen::Vector2d& center, double radius);
  static ObstacleSpec ellipse(const Eigen::Vector2d& center, const Eigen::Vector2d& semi_axes, double angle);
  static ObstacleSpec rectangle(const Eigen::Vector2d& center, const Eigen::Vector2d& size, double angle);
  static ObstacleSpec convex_polygon(const std::vector<Eigen::Vector2d>& vertices);
};

// Throws std::invalid_argument naming what is wrong (non-finite number, radius <= 0, fewer than 3
// polygon vertices, non-convex or degenerate polygon, ...).
void validate(const ObstacleSpec& spec);

struct DistanceQuery {
  // Signed distance between the vehicle sphere and the obstacle: > 0 apart, < 0 penetrating.
  // Exception: with the vehicle's centre inside an ellipsoid, FCL's MPR estimate, which
  // overstates the depth (up to the largest semi-axis at the centre) but stays continuous.
  double distance = 0.0;
  // d distance / d vehicle_position (unit length; from the nearest points).
  Eigen::Vector3d gradient = Eigen::Vector3d::UnitX();
  // Nearest point on the obstacle (world).
  Eigen::Vector3d obstacle_point = Eigen::Vector3d::Zero();
  int obstacle = -1;  // index in the map
};

// Queries are const and touch no shared mutable state: concurrent queries on one map are safe,
// changes (add, clear, assignment) need exclusive access. A moved-from map may only be assigned
// to or destroyed. Queries throw std::invalid_argument for a non-finite position and
// std::out_of_range for a bad index.
//
// Broadphase: a uniform x-y grid of the obstacles' bounding boxes, searched in rings of cells
// around the position, with bounding-sphere and bounding-box lower bounds. Narrowphase: FCL, from
// the vehicle's centre (the ball's distance is that minus R, exactly, for convex obstacles):
// spheres and boxes by FCL's closed forms, ellipsoids by GJK outside and FCL's MPR contact inside
// (see DistanceQuery), polytopes as an FCL triangle mesh outside and by their face planes inside.
// For a primitive symmetric about z = 0 and a position with z = 0, the gradient and the nearest
// point stay in the plane.
class ObstacleMap {
 public:
  explicit ObstacleMap(double vehicle_radius);
  ~ObstacleMap();
  ObstacleMap(const ObstacleMap&);
  ObstacleMap& operator=(const ObstacleMap&);
  ObstacleMap(ObstacleMap&&) noexcept;
  ObstacleMap& operator=(ObstacleMap&&) noexcept;

  // Each change bumps version().
  int add(const ObstacleSpec& spec);  // validates; returns the index
  // Adds every spec, or none when one is invalid (std::invalid_argument naming its index); one
  // version bump and one broadphase rebuild for all, so building an n-obstacle map is O(n log n), not
  // the O(n²) of n add() calls.
  void add_all(const std::vector<ObstacleSpec>& specs);
  void clear();

  std::uint64_t version() const;
  int size() const;
  double vehicle_radius() const;
  const ObstacleSpec& spec(int index) const;  // as added, orientation normalised

  // Signed distance and gradient to one obstacle.
  DistanceQuery distance(int index, const Eigen::Vector3d& vehicle_position) const;
  // The nearest obstacle (broadphase + FCL narrowphase). obstacle == -1 and distance = +inf if empty.
  DistanceQuery nearest(const Eigen::Vector3d& vehicle_position) const;
  // Only the value of the smallest signed distance; cheapest query (used by the DSM's prediction).
  double min_distance(const Eigen::Vector3d& vehicle_position) const;
  // Every obstacle whose signed distance is <= cutoff, nearest first (appended to out after clear).
  void within(const Eigen::Vector3d& vehicle_position, double cutoff, std::vector<DistanceQuery>& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fg::geometry
