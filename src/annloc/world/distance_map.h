#ifndef ANNLOC_WORLD_DISTANCE_MAP_H_
#define ANNLOC_WORLD_DISTANCE_MAP_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "Eigen/Core"
#include "annloc/world/occupancy_grid.h"

namespace annloc {

// Exact squared Euclidean distance transform of a binary image, in cell
// units: out[i] = min over sources j of |p_i - p_j|^2 (cells as integer
// points), or +infinity when there is no source. Linear time, two passes of
// the 1-D lower-envelope-of-parabolas algorithm of Felzenszwalb & Huttenlocher,
// "Distance Transforms of Sampled Functions", Theory of Computing 8 (2012).
// 'is_source' has width * height entries, row-major (index y * width + x).
std::vector<float> SquaredDistanceTransform(const std::vector<uint8_t>& is_source, int width,
                                            int height);

// The distance from every cell centre of a grid to the nearest occupied cell
// centre (metres), capped at 'max_distance_m'. This is the "likelihood
// field" lookup of Thrun, Burgard & Fox, "Probabilistic Robotics" (2005),
// section 6.4, and the free-space bound used by the accelerated ray caster.
// Occupied cells read 0. A grid without occupied cells reads max everywhere.
//
// Immutable after construction; thread-safe for concurrent const calls.
class DistanceMap {
 public:
  DistanceMap() = default;
  // max_distance_m: the cap (m, > 0, finite). unknown_is_occupied: the
  // unknown region is a solid obstacle whose surface - the unknown cells
  // with a known (free or occupied) 8-neighbour - reads 0. Every known
  // cell then reads the same as if every unknown cell were an obstacle (its
  // nearest unknown cell is always a surface cell: a step from an interior
  // cell towards it would be closer), but a point deep inside the unknown
  // region reads its depth: a laser endpoint there passed through what the
  // simulator's rays cannot, and a likelihood field must not score it as
  // a hit (else a global filter can settle near the map's edge, where beams
  // end in the unknown outside).
  DistanceMap(const OccupancyGrid& grid, double max_distance_m, bool unknown_is_occupied = false);

  // Distance (m) from the centre of 'c' to the nearest occupied cell centre,
  // capped at max_distance(); cells outside the grid read max_distance().
  double At(const CellIndex& c) const {
    if (c.x < 0 || c.y < 0 || c.x >= width_ || c.y >= height_) return max_distance_;
    return data_[static_cast<size_t>(c.y) * width_ + c.x];
  }
  // At() of the cell that contains map point 'map_point'.
  double AtPoint(const Eigen::Vector2d& map_point) const;

  double max_distance() const { return max_distance_; }
  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  // Row-major distances (m) as float, index y * width + x.
  const std::vector<float>& data() const { return data_; }
  // Bytes held at run time.
  size_t ByteSize() const { return data_.size() * sizeof(float); }

 private:
  int width_ = 0;
  int height_ = 0;
  double resolution_ = 1.0;
  Pose2D origin_;
  double max_distance_ = 0.0;
  std::vector<float> data_;
};

}  // namespace annloc

#endif  // ANNLOC_WORLD_DISTANCE_MAP_H_
