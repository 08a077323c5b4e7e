#ifndef ANNLOC_SIM_FREE_SPACE_H_
#define ANNLOC_SIM_FREE_SPACE_H_

#include <optional>
#include <vector>

#include "Eigen/Core"
#include "annloc/world/occupancy_grid.h"

namespace annloc {

// The free space of a grid as a disc-shaped robot sees it.
//
// clearance(c) is the Euclidean distance (m) from the centre of cell c to the
// nearest *edge* of a blocking cell, where blocking means occupied, unknown,
// or outside the grid (the grid is treated as surrounded by walls). It is the
// exact distance transform of Felzenszwalb & Huttenlocher, "Distance
// Transforms of Sampled Functions", Theory of Computing 8 (2012), computed
// between cell centres, minus half a cell (centre-to-edge along an axis), so
// it never overestimates the true clearance by more than res * (sqrt(2) - 1)
// / 2 (diagonal neighbours).
//
// A cell is "traversable" for a robot of radius r when clearance >= r; the
// set of traversable cells is the free space eroded by the robot (the
// configuration space of a disc). Thread-compatible.
class FreeSpace {
 public:
  FreeSpace() = default;
  explicit FreeSpace(const OccupancyGrid& grid);

  const OccupancyGrid& grid() const { return *grid_; }
  int width() const { return width_; }
  int height() const { return height_; }
  // Clearance (m) of cell 'c' (0 for blocking and outside cells).
  double Clearance(const CellIndex& c) const;
  // Clearance of the cell containing map point 'p'.
  double ClearanceAt(const Eigen::Vector2d& p) const;

  // True when a disc of 'radius' (m) centred on 'p' overlaps no blocking
  // cell: exact test of the disc against the squares of the cells around it.
  bool DiscIsFree(const Eigen::Vector2d& p, double radius) const;

  // True when every point of the segment [a, b], sampled at most a quarter
  // cell apart, lies in a cell with clearance >= 'clearance' (m), and where
  // consecutive samples cross a cell corner both side cells qualify too.
  bool SegmentIsClear(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double clearance) const;

  // Labels the connected components of the cells with clearance >=
  // 'clearance' (8-connected, diagonal steps only when both side cells
  // qualify, as in PlanPath); returns one label per cell (row-major, -1 for cells below
  // the clearance) and writes the number of components.
  std::vector<int> Components(double clearance, int* count) const;
  // The cells of the largest such component (ties: the lowest label, i.e.
  // the first in row-major order). Empty when no cell has the clearance.
  std::vector<CellIndex> LargestComponent(double clearance) const;

  // Shortest 8-connected path (breadth-first, diagonal moves allowed only
  // when both side cells are traversable) between the cells containing 'a'
  // and 'b' through cells with clearance >= 'clearance', simplified by
  // line-of-sight shortcutting (SegmentIsClear). Returns the map points of
  // the simplified path from a to b (a and b included), or nullopt when b is
  // unreachable or either end is not traversable.
  std::optional<std::vector<Eigen::Vector2d>> PlanPath(const Eigen::Vector2d& a,
                                                       const Eigen::Vector2d& b,
                                                       double clearance) const;

 private:
  size_t Index(int x, int y) const { return static_cast<size_t>(y) * width_ + x; }

  const OccupancyGrid* grid_ = nullptr;
  int width_ = 0;
  int height_ = 0;
  std::vector<float> clearance_;
  std::vector<uint8_t> blocking_;
};

}  // namespace annloc

#endif  // ANNLOC_SIM_FREE_SPACE_H_
