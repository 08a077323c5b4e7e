#ifndef ANNLOC_SENSOR_RAY_CASTER_H_
#define ANNLOC_SENSOR_RAY_CASTER_H_

#include <vector>

#include "Eigen/Core"
#include "annloc/world/occupancy_grid.h"

namespace annloc {

struct RayCasterOptions {
  // Unknown cells stop a ray like occupied ones (true, the default: an
  // unexplored region reads as a wall, as in Stage) or let it pass (false).
  bool unknown_is_occupied = true;
};

// Exact ray casting on an occupancy grid: the distance from a continuous
// origin to the first boundary of the first blocking cell along the ray,
// found by cell traversal (Amanatides & Woo, "A Fast Voxel Traversal
// Algorithm", Eurographics 1987). Rays that leave the grid report max_range;
// a ray starting inside a blocking cell reports 0.
//
// Keeps a reference to the grid: the grid must outlive the caster.
// Thread-safe for concurrent const calls.
class RayCaster {
 public:
  explicit RayCaster(const OccupancyGrid& grid, RayCasterOptions options = {});

  // Distance (m) from 'origin' (map frame) along direction 'angle' (rad, map
  // frame) to the first blocking cell, or max_range if none is within it.
  double Cast(const Eigen::Vector2d& origin, double angle, double max_range) const;
  // Same with the direction given as a unit vector (cos, sin).
  double CastDir(const Eigen::Vector2d& origin, double dx, double dy,
                 double max_range) const;

  const OccupancyGrid& grid() const { return grid_; }
  bool IsBlocking(int x, int y) const {
    return blocking_[static_cast<size_t>(y) * grid_.width() + x] != 0;
  }

 private:
  const OccupancyGrid& grid_;
  RayCasterOptions options_;
  std::vector<uint8_t> blocking_;
};

}  // namespace annloc

#endif  // ANNLOC_SENSOR_RAY_CASTER_H_
