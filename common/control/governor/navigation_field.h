#pragma once
// The ERG navigation field ρ(v, r) of (23)-(25): attraction to r, bounded linear repulsion from
// obstacles within the influence margin ζ, and circulation around them. Obstacles are any convex
// primitive of the map: C_j(v) is the signed clearance of the vehicle at v to obstacle j and the
// unit gradient of C_j replaces the radial direction (v − o_j)^ of the circular case.
//
// Beyond the paper, the committed-side mode (NavigationFieldMode::kCommittedSide). The paper's sign
// rule for α makes the circulation follow the tangential part of the attraction, which on a flat face
// (a box, a polygon, a long ellipse) points at the foot of the perpendicular from r: there the field
// has a stable equilibrium and v stops, the Case 1-B argument holding for circles only. This mode
// circulates only around obstacles that block the straight way from v to the goal r* (the segment
// dips below the static margin δ_o; r* = r for an admissible r), together with their clusters: the
// obstacles joined to them by gaps the vehicle cannot pass (narrower than 2 (R_UAV + δ_o), where
// Assumption 6 fails), which are one obstacle for the way round. Each obstacle's sense is chosen when
// it begins to block: the sense of another obstacle blocking at the same time, else the shorter way
// round the blocking clusters' silhouette toward r*; it is kept (hysteresis) while v stays within ζ
// of that obstacle and r* is unchanged. The circulation is the tangent of those obstacles' weighted
// normals in the nearest one's sense, so that in a notch between two of them it points along both,
// and it cancels the part of the attraction that pulls against that sense; its gain is
// nf_boundary_circulation (by default |α|; a larger one goes round faster, README).
// Repulsion is (25)'s, plus that of the other obstacles of the blocking clusters near v. Where
// nothing blocks but r* lies on the boundary v is on (an inadmissible r), circulation leads along it
// toward r*, with |α|.
// The field is planar (the plane z = 0, circulation about +z), as the paper's is.
#include "common/control/tuning.h"
#include "common/geometry/obstacle_map.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace fg::control {

struct NavigationFieldParts {
  Eigen::Vector3d attraction = Eigen::Vector3d::Zero();   // (24a)
  Eigen::Vector3d repulsion = Eigen::Vector3d::Zero();    // (24b)
  Eigen::Vector3d circulation = Eigen::Vector3d::Zero();  // (24c)
  int worst_obstacle = -1;                                // j* of (25), -1 if none within ζ
  int side = 0;  // committed-side mode: +1 counter-clockwise about +z, −1 clockwise, 0 no circulation
  Eigen::Vector3d total() const { return attraction + repulsion + circulation; }  // (23)
};

class NavigationField {
 public:
  explicit NavigationField(const GovernorTuning& tuning);

  // The tangent of obstacle j for circulation: the unit direction orthogonal to the obstacle's
  // gradient n that points the same way as the net attraction + repulsion field (the sign rule of
  // α_oj in the text); in the plane this is ±[n_2, −n_1]ᵀ of (24c). If the net field is parallel to
  // n (a saddle), the counter-clockwise tangent about +z is taken.
  static Eigen::Vector3d circulation_direction(const Eigen::Vector3d& n, const Eigen::Vector3d& net);

  // Whether the segment from v to r comes closer to obstacle j than `level` (the signed distance is
  // convex along a segment, so a minimum search along it is exact).
  static bool blocks(const geometry::ObstacleMap& map, int obstacle, const Eigen::Vector3d& v, const Eigen::Vector3d& r,
                     double level);

  // ρ(v, r) in world coordinates (positions of the vehicle's reference). `goal` is the point of R_δ
  // the vehicle is to reach, r* (r itself when admissible): only the committed-side mode uses it, and
  // remembers its choices between calls: reset() forgets them.
  NavigationFieldParts evaluate(const Eigen::Vector3d& v, const Eigen::Vector3d& r, const Eigen::Vector3d& goal,
                                const geometry::ObstacleMap& map);
  NavigationFieldParts evaluate(const Eigen::Vector3d& v, const Eigen::Vector3d& r, const geometry::ObstacleMap& map) {
    return evaluate(v, r, r, map);
  }
  void reset();

 private:
  double weight(const geometry::DistanceQuery& q) const;  // of (24b)
  void paper_terms(NavigationFieldParts& parts) const;
  void committed_terms(const Eigen::Vector3d& v, const Eigen::Vector3d& goal, const geometry::ObstacleMap& map,
                       NavigationFieldParts& parts);
  int shorter_side(const Eigen::Vector3d& v, const Eigen::Vector3d& r, const geometry::ObstacleMap& map,
                   const Eigen::Vector3d& normal, const std::vector<int>& clusters);

  // A committed sense, for the obstacle whose support_point(spec, 0) is `key` (indices change with
  // the map's versions, obstacles do not).
  struct Commitment {
    Eigen::Vector3d key;
    int side;
  };
  const int* commitment(const geometry::ObstacleMap& map, int obstacle) const;
  // The cluster of an obstacle (an index into members_), found on demand and kept for the map's
  // version.
  int cluster(const geometry::ObstacleMap& map, int obstacle);

  double eta_, zeta_, delta_, alpha_, boundary_alpha_;
  NavigationFieldMode mode_;
  std::vector<Commitment> commitments_;
  Eigen::Vector3d committed_goal_ = Eigen::Vector3d::Constant(1e300);  // the r* they were made for
  std::vector<geometry::DistanceQuery> nearby_;                        // scratch, reused between calls
  std::vector<geometry::DistanceQuery> blocking_;                      // scratch
  std::vector<geometry::DistanceQuery> candidates_;                    // scratch
  std::uint64_t cluster_version_ = 0;
  std::vector<int> cluster_of_;            // per obstacle, -1: not yet known
  std::vector<std::vector<int>> members_;  // per cluster found
};

}  // namespace fg::control
