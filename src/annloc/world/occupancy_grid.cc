#include "annloc/world/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "annloc/common/error.h"

namespace annloc {
namespace {

int8_t DefaultValue(CellState s) {
  switch (s) {
    case CellState::kFree:
      return 0;
    case CellState::kOccupied:
      return 100;
    case CellState::kUnknown:
      return -1;
  }
  return -1;
}

}  // namespace

OccupancyGrid::OccupancyGrid(int width, int height, double resolution, const Pose2D& origin,
                             CellState fill)
    : width_(width), height_(height), resolution_(resolution), origin_(origin) {
  Require(width > 0 && height > 0, "occupancy grid: width and height must be > 0");
  Require(resolution > 0 && std::isfinite(resolution),
          "occupancy grid: resolution must be a positive number");
  Require(origin.IsFinite(), "occupancy grid: origin must be finite");
  const size_t n = static_cast<size_t>(width) * height;
  state_.assign(n, fill);
  value_.assign(n, DefaultValue(fill));
}

void OccupancyGrid::Set(const CellIndex& c, CellState s) { Set(c, s, DefaultValue(s)); }

void OccupancyGrid::Set(const CellIndex& c, CellState s, int8_t value) {
  const size_t i = Linear(c);
  state_[i] = s;
  value_[i] = value;
}

Eigen::Vector2d OccupancyGrid::MapToGrid(const Eigen::Vector2d& p) const {
  const double c = std::cos(origin_.theta), s = std::sin(origin_.theta);
  const double dx = p.x() - origin_.x, dy = p.y() - origin_.y;
  return {c * dx + s * dy, -s * dx + c * dy};
}

Eigen::Vector2d OccupancyGrid::GridToMap(const Eigen::Vector2d& g) const { return origin_ * g; }

CellIndex OccupancyGrid::WorldToCell(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d g = MapToGrid(p) / resolution_;
  // Clamp before the cast so that far-away points do not overflow int.
  const double lim = 1e9;
  return {static_cast<int>(std::floor(std::clamp(g.x(), -lim, lim))),
          static_cast<int>(std::floor(std::clamp(g.y(), -lim, lim)))};
}

Eigen::Vector2d OccupancyGrid::CellCenter(const CellIndex& c) const {
  return GridToMap({(c.x + 0.5) * resolution_, (c.y + 0.5) * resolution_});
}

Eigen::Vector2d OccupancyGrid::MinCorner() const {
  Eigen::Vector2d m = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  for (double gx : {0.0, width_ * resolution_}) {
    for (double gy : {0.0, height_ * resolution_}) {
      m = m.cwiseMin(GridToMap({gx, gy}));
    }
  }
  return m;
}

Eigen::Vector2d OccupancyGrid::MaxCorner() const {
  Eigen::Vector2d m = Eigen::Vector2d::Constant(-std::numeric_limits<double>::infinity());
  for (double gx : {0.0, width_ * resolution_}) {
    for (double gy : {0.0, height_ * resolution_}) {
      m = m.cwiseMax(GridToMap({gx, gy}));
    }
  }
  return m;
}

int OccupancyGrid::CountState(CellState s) const {
  return static_cast<int>(std::count(state_.begin(), state_.end(), s));
}

}  // namespace annloc
