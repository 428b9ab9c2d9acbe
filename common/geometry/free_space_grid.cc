#include "common/geometry/free_space_grid.h"

#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>
#include <utility>

namespace fg::geometry {

FreeSpaceGrid::FreeSpaceGrid(const ObstacleMap& map, const Eigen::Vector2d& lower, const Eigen::Vector2d& upper,
                             double cell, double clearance)
    : lower_(lower), cell_(cell) {
  if (!(cell > 0.0) || !(upper.array() > lower.array()).all())
    throw std::invalid_argument("FreeSpaceGrid: need cell > 0 and upper > lower");
  columns_ = static_cast<int>(std::ceil((upper.x() - lower.x()) / cell));
  rows_ = static_cast<int>(std::ceil((upper.y() - lower.y()) / cell));
  free_.assign(static_cast<std::size_t>(columns_) * static_cast<std::size_t>(rows_), 0);
  for (int row = 0; row < rows_; ++row)
    for (int column = 0; column < columns_; ++column) {
      const Eigen::Vector3d centre(lower.x() + (column + 0.5) * cell, lower.y() + (row + 0.5) * cell, 0.0);
      const bool open = map.size() == 0 || map.min_distance(centre) >= clearance;
      free_[static_cast<std::size_t>(row) * static_cast<std::size_t>(columns_) + static_cast<std::size_t>(column)] =
          open;
    }
}

std::optional<int> FreeSpaceGrid::index_of(const Eigen::Vector2d& p) const {
  const int column = static_cast<int>(std::floor((p.x() - lower_.x()) / cell_));
  const int row = static_cast<int>(std::floor((p.y() - lower_.y()) / cell_));
  if (column < 0 || row < 0 || column >= columns_ || row >= rows_) return std::nullopt;
  return row * columns_ + column;
}

bool FreeSpaceGrid::free_cell(int column, int row) const {
  return column >= 0 && row >= 0 && column < columns_ && row < rows_ &&
         free_[static_cast<std::size_t>(row) * static_cast<std::size_t>(columns_) + static_cast<std::size_t>(column)];
}

bool FreeSpaceGrid::free_at(const Eigen::Vector2d& p) const {
  const auto i = index_of(p);
  return i && free_[static_cast<std::size_t>(*i)];
}

std::optional<double> FreeSpaceGrid::path_length(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  const auto start = index_of(a), goal = index_of(b);
  if (!start || !goal || !free_[static_cast<std::size_t>(*start)] || !free_[static_cast<std::size_t>(*goal)])
    return std::nullopt;
  // Moves (dc, dr), and for each the cells besides the target that the move's segment crosses.
  struct Move {
    int dc, dr;
    double length;
  };
  std::vector<Move> moves;
  for (int dc = -2; dc <= 2; ++dc)
    for (int dr = -2; dr <= 2; ++dr) {
      const int big = std::max(std::abs(dc), std::abs(dr)), small = std::min(std::abs(dc), std::abs(dr));
      if (big == 0 || (big == 2 && small != 1)) continue;  // the 8 neighbours and the 8 knight's moves
      moves.push_back({dc, dr, cell_ * std::hypot(dc, dr)});
    }
  auto crossed_free = [&](int column, int row, const Move& m) {
    if (std::abs(m.dc) + std::abs(m.dr) == 1) return true;
    if (std::abs(m.dc) == 1 && std::abs(m.dr) == 1)
      return free_cell(column + m.dc, row) && free_cell(column, row + m.dr);
    // A knight's move crosses the two cells beside its long leg's midpoint.
    if (std::abs(m.dc) == 2) {
      const int step = m.dc / 2;
      return free_cell(column + step, row) && free_cell(column + step, row + m.dr);
    }
    const int step = m.dr / 2;
    return free_cell(column, row + step) && free_cell(column + m.dc, row + step);
  };
  const std::size_t cells = free_.size();
  std::vector<double> distance(cells, std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  distance[static_cast<std::size_t>(*start)] = 0.0;
  queue.push({0.0, *start});
  while (!queue.empty()) {
    const auto [d, index] = queue.top();
    queue.pop();
    if (d > distance[static_cast<std::size_t>(index)]) continue;
    if (index == *goal) return d;
    const int column = index % columns_, row = index / columns_;
    for (const auto& m : moves) {
      const int c = column + m.dc, r = row + m.dr;
      if (!free_cell(c, r) || !crossed_free(column, row, m)) continue;
      const int next = r * columns_ + c;
      if (d + m.length < distance[static_cast<std::size_t>(next)]) {
        distance[static_cast<std::size_t>(next)] = d + m.length;
        queue.push({d + m.length, next});
      }
    }
  }
  return std::nullopt;
}

}  // namespace fg::geometry
