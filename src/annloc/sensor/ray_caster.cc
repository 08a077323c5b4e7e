#include "annloc/sensor/ray_caster.h"

#include <cmath>
#include <limits>

namespace annloc {

RayCaster::RayCaster(const OccupancyGrid& grid, RayCasterOptions options)
    : grid_(grid), options_(options) {
  const auto& st = grid.states();
  blocking_.resize(st.size());
  for (size_t i = 0; i < st.size(); ++i) {
    blocking_[i] = st[i] == CellState::kOccupied ||
                   (options_.unknown_is_occupied && st[i] == CellState::kUnknown);
  }
}

double RayCaster::Cast(const Eigen::Vector2d& origin, double angle,
                       double max_range) const {
  return CastDir(origin, std::cos(angle), std::sin(angle), max_range);
}

double RayCaster::CastDir(const Eigen::Vector2d& origin, double dx, double dy,
                          double max_range) const {
  const double inv_res = 1.0 / grid_.resolution();
  const Pose2D& o = grid_.origin();
  const double c = std::cos(o.theta), s = std::sin(o.theta);
  // Origin and direction in cell units of the grid frame.
  const double px = (c * (origin.x() - o.x) + s * (origin.y() - o.y)) * inv_res;
  const double py = (-s * (origin.x() - o.x) + c * (origin.y() - o.y)) * inv_res;
  const double ux = c * dx + s * dy;
  const double uy = -s * dx + c * dy;
  const double t_max = max_range * inv_res;
  const int w = grid_.width(), h = grid_.height();

  int cx = static_cast<int>(std::floor(px));
  int cy = static_cast<int>(std::floor(py));
  const int step_x = ux > 0 ? 1 : -1;
  const int step_y = uy > 0 ? 1 : -1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double dt_x = ux != 0 ? std::abs(1.0 / ux) : kInf;
  const double dt_y = uy != 0 ? std::abs(1.0 / uy) : kInf;
  double next_x = ux > 0 ? (cx + 1 - px) * dt_x : ux < 0 ? (px - cx) * dt_x : kInf;
  double next_y = uy > 0 ? (cy + 1 - py) * dt_y : uy < 0 ? (py - cy) * dt_y : kInf;
  double t = 0.0;
  while (t <= t_max) {
    if (cx < 0 || cy < 0 || cx >= w || cy >= h) return max_range;
    if (blocking_[static_cast<size_t>(cy) * w + cx]) {
      return std::min(t, t_max) * grid_.resolution();
    }
    if (next_x < next_y) {
      t = next_x;
      next_x += dt_x;
      cx += step_x;
    } else {
      t = next_y;
      next_y += dt_y;
      cy += step_y;
    }
  }
  return max_range;
}

}  // namespace annloc
