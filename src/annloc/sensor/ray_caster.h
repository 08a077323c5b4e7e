#ifndef ANNLOC_SENSOR_RAY_CASTER_H_
#define ANNLOC_SENSOR_RAY_CASTER_H_

// Exact 2-D ray casting on an occupancy grid.
//
//   const RayCaster caster(grid);            // precomputes once per grid
//   double r = caster.Cast({1.0, 2.0}, 0.3, /*max_range=*/8.0);
//
// The result is the exact distance to the first cell boundary of the first
// blocking cell along the ray, as a pure cell traversal finds it; the default
// accelerated path skips free space but returns the same answer.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "Eigen/Core"
#include "annloc/world/occupancy_grid.h"

namespace annloc {

struct RayCasterOptions {
  // Unknown cells stop a ray like occupied ones (true, the default: an
  // unexplored region reads as a wall, as in Stage) or let it pass (false).
  bool unknown_is_occupied = true;
  // Skip free space with a precomputed clearance map (true, the default) or
  // use the pure cell traversal for every ray (false, for benchmarks). Both
  // give the same ranges (up to floating-point rounding, < 1e-9 m).
  bool skip_free_space = true;
};

// Exact ray casting on an occupancy grid: the distance from a continuous
// origin to the first boundary of the first blocking cell along the ray,
// found by cell traversal (Amanatides & Woo, "A Fast Voxel Traversal
// Algorithm", Eurographics 1987). Rays that leave the grid report max_range;
// a ray that starts inside a blocking cell or outside the grid reports 0 or
// max_range respectively. Traversal is 4-connected (one axis per step), so
// a wall of diagonally touching cells never lets a ray through.
//
// Acceleration (sphere tracing on a grid, cf. Hart, "Sphere tracing", The
// Visual Computer 12, 1996, and the distance-transform casters of the
// rangelibc library, Walsh & Karaman, ICRA 2018): for every cell c the
// constructor stores the clearance r(c) = min distance from any point of the
// closed cell c to any point of any blocking cell. It equals the exact
// Euclidean distance transform (Felzenszwalb & Huttenlocher 2012) of the
// blocking cells dilated by one cell in the Chebyshev sense, because the
// closest point of the 3x3 block around b to an integer c is
// b + clamp(c - b, -1, 1). A ray in cell c can therefore advance by r(c)
// (minus a margin for rounding) without entering a blocking cell; near the
// walls, where r(c) < 1 cell, the exact traversal takes over and finds the
// same face as the pure traversal would.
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
  double CastDir(const Eigen::Vector2d& origin, double dx, double dy, double max_range) const;
  // Casts 'n' rays from one origin (a laser scan): ray i points along
  // 'heading' + beam_i (map frame, rad), where cos_beam[i], sin_beam[i] are
  // the cosine and sine of beam_i. out[i] = CastDir(origin, ...) for each,
  // with the per-ray set-up shared.
  void CastFan(const Eigen::Vector2d& origin, double heading, const double* cos_beam,
               const double* sin_beam, int n, double max_range, double* out) const;
  // The pure Amanatides-Woo traversal, one cell at a time, whatever the
  // options say. Visible for testing (the reference for CastDir) and for
  // benchmarks.
  double CastDirTraversal(const Eigen::Vector2d& origin, double dx, double dy,
                          double max_range) const;

  const OccupancyGrid& grid() const { return grid_; }
  const RayCasterOptions& options() const { return options_; }
  // REQUIRES: grid().Contains({x, y}).
  bool IsBlocking(int x, int y) const { return (cells_[Padded(x, y)] & 1u) != 0; }
  // Free-space clearance of cell (x, y) in cells, as stored (rounded down to
  // 1/8 cell, capped at 4095 cells). Visible for testing.
  double ClearanceCells(int x, int y) const {
    return (cells_[Padded(x, y)] >> 1) * (1.0 / kClearanceScale);
  }
  // Bytes the caster holds in addition to the grid.
  size_t ByteSize() const { return cells_.size() * sizeof(uint16_t); }

 private:
  static constexpr int kClearanceScale = 8;
  // Cells are stored with a one-cell border (marked kOutside) so that the
  // traversal needs no bounds checks.
  static constexpr uint16_t kOutside = 0xffff;

  size_t Padded(int x, int y) const { return static_cast<size_t>(y + 1) * padded_width_ + (x + 1); }

  // Traversal from grid-frame cell coordinates (px, py) along (ux, uy),
  // both in cell units, up to t_max cells.
  template <bool kSkip>
  double Traverse(double px, double py, double ux, double uy, double t_max, double max_range) const;

  const OccupancyGrid& grid_;
  RayCasterOptions options_;
  double cos_origin_ = 1.0;
  double sin_origin_ = 0.0;
  double inv_resolution_ = 1.0;
  int padded_width_ = 2;
  // Per cell of the padded grid: bit 0 = the ray stops (blocking cell, or
  // kOutside on the border); bits 1..15 = clearance in 1/8 cells.
  std::vector<uint16_t> cells_;
};

}  // namespace annloc

#endif  // ANNLOC_SENSOR_RAY_CASTER_H_
