#include "common/geometry/sensed_world.h"

#include <algorithm>

namespace fg::geometry {

SensedWorld::SensedWorld(const ObstacleMap& truth, double radius)
    : truth_(&truth), radius_(radius), known_(static_cast<std::size_t>(truth.size()), radius == 0.0) {}

bool SensedWorld::sense(const Eigen::Vector3d& position) {
  bool grew = false;
  for (int i = 0; i < truth_->size(); ++i) {
    const auto index = static_cast<std::size_t>(i);
    if (!known_[index] && truth_->distance(i, position).distance <= radius_) known_[index] = grew = true;
  }
  const bool moved = radius_ > 0.0 && (!sensed_ || (position - sensed_at_).norm() > kRefresh * radius_);
  sensed_ = true;
  if (!grew && !moved) return false;
  sensed_at_ = position;
  return true;
}

ObstacleMap SensedWorld::known_map() const {
  ObstacleMap map(truth_->vehicle_radius());
  std::vector<ObstacleSpec> known;
  for (int i = 0; i < truth_->size(); ++i)
    if (known_[static_cast<std::size_t>(i)]) known.push_back(truth_->spec(i));
  map.add_all(known);
  return map;
}

std::vector<std::uint32_t> SensedWorld::known_ids() const {
  std::vector<std::uint32_t> ids;
  for (int i = 0; i < truth_->size(); ++i)
    if (known_[static_cast<std::size_t>(i)]) ids.push_back(static_cast<std::uint32_t>(i));
  return ids;
}

int SensedWorld::known_count() const { return static_cast<int>(std::count(known_.begin(), known_.end(), true)); }

}  // namespace fg::geometry
