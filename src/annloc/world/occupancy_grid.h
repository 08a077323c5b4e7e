#ifndef ANNLOC_WORLD_OCCUPANCY_GRID_H_
#define ANNLOC_WORLD_OCCUPANCY_GRID_H_

#include <cstdint>
#include <vector>

#include "Eigen/Core"
#include "annloc/geometry/pose2d.h"

namespace annloc {

// What a cell holds, as far as ray casting and planning are concerned.
enum class CellState : uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };

// Integer cell index; (0, 0) is the cell at the grid origin (bottom-left in
// the map frame, as in ROS nav_msgs/OccupancyGrid).
struct CellIndex {
  int x = 0;
  int y = 0;
  friend bool operator==(const CellIndex&, const CellIndex&) = default;
};

// A 2-D occupancy grid in the ROS map convention: 'width' x 'height' square
// cells of 'resolution' metres; 'origin' is the pose (in the map frame) of
// the lower-left corner of cell (0, 0), rotation included. Row y = 0 is the
// bottom row (the image's last row). Each cell keeps its state and its
// occupancy value in ROS units (0..100, -1 unknown).
//
// Thread-compatible: const methods may be called concurrently.
class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  // All cells start in 'fill'. Requires width, height > 0 and resolution > 0.
  OccupancyGrid(int width, int height, double resolution, const Pose2D& origin = {},
                CellState fill = CellState::kFree);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  const Pose2D& origin() const { return origin_; }
  bool empty() const { return width_ == 0 || height_ == 0; }
  // Size of the grid in metres (width, height).
  Eigen::Vector2d size_m() const { return {width_ * resolution_, height_ * resolution_}; }

  bool Contains(const CellIndex& c) const {
    return c.x >= 0 && c.y >= 0 && c.x < width_ && c.y < height_;
  }
  CellState state(const CellIndex& c) const { return state_[Linear(c)]; }
  CellState state(int x, int y) const { return state_[Linear({x, y})]; }
  // Occupancy in ROS units: 0 free .. 100 occupied, -1 unknown.
  int8_t value(const CellIndex& c) const { return value_[Linear(c)]; }
  // Sets the state and the matching ROS value (0, 100, -1).
  void Set(const CellIndex& c, CellState s);
  // Sets the state and an explicit ROS value (for map_server 'scale' mode).
  void Set(const CellIndex& c, CellState s, int8_t value);

  // Cells outside the grid count as unknown.
  bool IsOccupied(const CellIndex& c) const {
    return Contains(c) && state(c) == CellState::kOccupied;
  }
  bool IsFree(const CellIndex& c) const { return Contains(c) && state(c) == CellState::kFree; }

  // Map frame (m) <-> grid frame (m, origin at the corner of cell (0,0), axes
  // along the cells).
  Eigen::Vector2d MapToGrid(const Eigen::Vector2d& p) const;
  Eigen::Vector2d GridToMap(const Eigen::Vector2d& g) const;
  // The cell that contains map point 'p' (may lie outside the grid).
  CellIndex WorldToCell(const Eigen::Vector2d& p) const;
  // The centre of cell 'c' in the map frame.
  Eigen::Vector2d CellCenter(const CellIndex& c) const;
  // True when 'p' lies in a free cell.
  bool IsFreeAt(const Eigen::Vector2d& p) const { return IsFree(WorldToCell(p)); }

  // Bounding box of the grid in the map frame.
  Eigen::Vector2d MinCorner() const;
  Eigen::Vector2d MaxCorner() const;

  const std::vector<CellState>& states() const { return state_; }
  const std::vector<int8_t>& values() const { return value_; }
  int CountState(CellState s) const;

  // Bytes the grid occupies at run time (state + value arrays).
  size_t ByteSize() const { return state_.size() + value_.size(); }

  size_t Linear(const CellIndex& c) const { return static_cast<size_t>(c.y) * width_ + c.x; }

 private:
  int width_ = 0;
  int height_ = 0;
  double resolution_ = 0.05;
  Pose2D origin_;
  std::vector<CellState> state_;
  std::vector<int8_t> value_;
};

}  // namespace annloc

#endif  // ANNLOC_WORLD_OCCUPANCY_GRID_H_
