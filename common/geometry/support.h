#pragma once
// Support points of the map's convex primitives (the point of a primitive farthest along a
// direction), which give an obstacle's silhouette seen along a line of travel, and the gap between
// two obstacles of a map, which says whether the vehicle can pass between them.
#include "common/geometry/obstacle_map.h"

#include <Eigen/Core>

namespace fg::geometry {

// argmax over the primitive's points p of direction · p (world coordinates). `direction` need not be
// unit length; a zero direction returns the primitive's centre (the vertices' mean for a polytope).
// Where a face is orthogonal to the direction, the middle of the face is taken.
// A planar polygon is taken as its polygon (the plane z = 0), not the prism it is extruded to.
Eigen::Vector3d support_point(const ObstacleSpec& spec, const Eigen::Vector3d& direction);

// The largest distance in the plane z = 0 from support_point(spec, 0) to a point of the primitive
// (from the support points in 32 directions: exact for rectangles and polygons, for ellipses within
// 0.5 %).
double bounding_radius(const ObstacleSpec& spec);

// The distance between obstacles a and b of `map` (<= 0 where they touch or overlap), by
// alternating projections with the map's nearest points (which converge to the closest points of
// two disjoint convex sets), to within `tolerance` [m].
double gap_between(const ObstacleMap& map, int a, int b, double tolerance = 1e-6);

}  // namespace fg::geometry
