#include "annloc/world/world.h"

#include <algorithm>
#include <cmath>

namespace annloc {

bool Item::Contains(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d local = pose.inverse() * p;
  if (shape == Shape::kCircle) return local.norm() <= radius;
  return std::abs(local.x()) <= 0.5 * size.x() && std::abs(local.y()) <= 0.5 * size.y();
}

std::optional<int> World::RoomAt(const Eigen::Vector2d& p) const {
  for (size_t i = 0; i < rooms.size(); ++i) {
    if (!rooms[i].is_door && rooms[i].area.Contains(p)) return static_cast<int>(i);
  }
  return std::nullopt;
}

std::optional<int> World::DoorAt(const Eigen::Vector2d& p) const {
  for (size_t i = 0; i < rooms.size(); ++i) {
    if (rooms[i].is_door && rooms[i].area.Contains(p)) return static_cast<int>(i);
  }
  return std::nullopt;
}

std::vector<std::string> World::RoomNames() const {
  std::vector<std::string> names;
  for (const Room& r : rooms) {
    if (!r.is_door) names.push_back(r.name);
  }
  return names;
}

void DrawItem(const Item& item, OccupancyGrid* grid) {
  // Visit only the cells under the item's bounding circle.
  const double reach = item.shape == Item::Shape::kCircle ? item.radius : 0.5 * item.size.norm();
  const Eigen::Vector2d c = item.pose.translation();
  const double res = grid->resolution();
  const CellIndex lo = grid->WorldToCell(c - Eigen::Vector2d(reach, reach));
  const CellIndex hi = grid->WorldToCell(c + Eigen::Vector2d(reach, reach));
  // With a rotated grid origin the box in cells must cover all four corners.
  const int margin = static_cast<int>(std::ceil(2 * reach / res)) + 1;
  const int x0 = std::max(0, std::min(lo.x, hi.x) - margin);
  const int x1 = std::min(grid->width() - 1, std::max(lo.x, hi.x) + margin);
  const int y0 = std::max(0, std::min(lo.y, hi.y) - margin);
  const int y1 = std::min(grid->height() - 1, std::max(lo.y, hi.y) + margin);
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      if (item.Contains(grid->CellCenter({x, y}))) {
        grid->Set({x, y}, CellState::kOccupied);
      }
    }
  }
}

OccupancyGrid DrawItems(const OccupancyGrid& base, const std::vector<Item>& items) {
  OccupancyGrid grid = base;
  for (const Item& item : items) DrawItem(item, &grid);
  return grid;
}

}  // namespace annloc
