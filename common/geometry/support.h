#pragma once
// Support points of the map's convex primitives: the point of a primitive farthest along a direction.
// They give an obstacle's silhouette seen along a line of travel (which way round is shorter).
#include "common/geometry/obstacle_map.h"

#include <Eigen/Core>

namespace fg::geometry {

// argmax over the primitive's points p of direction · p (world coordinates). `direction` need not be
// unit length; a zero direction returns the primitive's centre (the vertices' mean for a polytope).
// A planar polygon is taken as its polygon (the plane z = 0), not the prism it is extruded to.
Eigen::Vector3d support_point(const ObstacleSpec& spec, const Eigen::Vector3d& direction);

}  // namespace fg::geometry
