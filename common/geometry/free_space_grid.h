#pragma once
// The free space of a planar map (z = 0) on a grid: a cell is free when the vehicle at its centre
// keeps a clearance of at least `clearance` to every obstacle (V_δ's obstacle part for clearance δ_o).
// For judging arrival: whether a target is reachable at all, and how long the shortest way to it is.
#include "common/geometry/obstacle_map.h"

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace fg::geometry {

class FreeSpaceGrid {
 public:
  // Cells of side `cell` [m] covering [lower, upper].
  FreeSpaceGrid(const ObstacleMap& map, const Eigen::Vector2d& lower, const Eigen::Vector2d& upper, double cell,
                double clearance);

  bool free_at(const Eigen::Vector2d& p) const;  // false outside the grid
  // The shortest path between the cells of a and b through free cells, by Dijkstra over the 16
  // moves to the neighbours and the knight's moves (a move is allowed when every cell it crosses is
  // free); its length is at most 2.7 % above the shortest path through the same cells. nullopt when
  // either end is not free or no path exists.
  std::optional<double> path_length(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;

  int columns() const { return columns_; }
  int rows() const { return rows_; }
  double cell() const { return cell_; }

 private:
  std::optional<int> index_of(const Eigen::Vector2d& p) const;
  bool free_cell(int column, int row) const;

  Eigen::Vector2d lower_;
  double cell_;
  int columns_ = 0, rows_ = 0;
  std::vector<char> free_;  // row-major, columns_ per row
};

}  // namespace fg::geometry
