#pragma once
// The part of a ground-truth map a vehicle knows: an obstacle enters it once the vehicle has come
// within the sensing radius of it (signed distance of the vehicle), and stays. The known map keeps
// the ground truth's order, so that distances, and so the controllers' arithmetic, match a run that
// knew everything from the start. With the map goes where it was sensed: every obstacle within the
// radius of sensed_at() is in it (the governor's known region, DynamicSafetyMargin). Used by the
// perception service and by in-process runs alike.
#include "common/geometry/obstacle_map.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace fg::geometry {

class SensedWorld {
 public:
  // `radius` 0: every obstacle is known from the start (the paper).
  SensedWorld(const ObstacleMap& truth, double radius);

  // Takes in what is within the radius of the vehicle at `position`. True when there is a new map to
  // publish: it grew, or the vehicle is more than kRefresh of the radius from sensed_at() (so that the
  // known region follows the vehicle); sensed_at() is then `position`.
  static constexpr double kRefresh = 0.1;
  bool sense(const Eigen::Vector3d& position);
  const Eigen::Vector3d& sensed_at() const { return sensed_at_; }
  double radius() const { return radius_; }

  ObstacleMap known_map() const;                 // the known obstacles, in the truth's order
  std::vector<std::uint32_t> known_ids() const;  // their indices in the truth
  int known_count() const;

 private:
  const ObstacleMap* truth_;
  double radius_;
  std::vector<bool> known_;
  Eigen::Vector3d sensed_at_ = Eigen::Vector3d::Zero();
  bool sensed_ = false;  // sense() was called
};

}  // namespace fg::geometry
