#include "annloc/sim/item_moves.h"

#include <string>

#include "annloc/common/error.h"
#include "annloc/sim/free_space.h"

namespace annloc {

bool ItemFits(const Item& item, const OccupancyGrid& grid, double clear) {
  const FreeSpace fs(grid);
  const double r = item.shape == Item::Shape::kCircle ? item.radius : 0.5 * item.size.norm();
  const double res = grid.resolution();
  for (double dy = -r; dy <= r; dy += res * 0.5) {
    for (double dx = -r; dx <= r; dx += res * 0.5) {
      const Eigen::Vector2d p = item.pose.translation() + Eigen::Vector2d(dx, dy);
      if (!item.Contains(p)) continue;
      if (!grid.IsFreeAt(p) || fs.ClearanceAt(p) < clear) return false;
    }
  }
  return grid.IsFreeAt(item.pose.translation());
}

WorldSpec MoveItem(const WorldSpec& spec, size_t index, const Eigen::Vector2d& shift) {
  WorldSpec out = spec;
  Require(index < out.world.items.size(),
          "move item: world '" + spec.source + "' has no item " + std::to_string(index));
  Item& it = out.world.items[index];
  OccupancyGrid& g = out.world.grid;
  for (int y = 0; y < g.height(); ++y) {
    for (int x = 0; x < g.width(); ++x) {
      if (it.Contains(g.CellCenter({x, y}))) g.Set({x, y}, CellState::kFree);
    }
  }
  it.pose.x += shift.x();
  it.pose.y += shift.y();
  DrawItem(it, &g);
  // Other items whose cells were cleared (overlaps) are redrawn.
  for (size_t k = 0; k < out.world.items.size(); ++k) {
    if (k != index) DrawItem(out.world.items[k], &g);
  }
  out.source = spec.source + " (item '" + it.name + "' moved)";
  return out;
}

}  // namespace annloc
