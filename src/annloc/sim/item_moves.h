#ifndef ANNLOC_SIM_ITEM_MOVES_H_
#define ANNLOC_SIM_ITEM_MOVES_H_

// Moving a world's items (a changed environment, for networks that adapt at
// run time): where an item fits, and the world with the item moved.

#include <cstddef>

#include "Eigen/Core"
#include "annloc/sim/world_spec.h"
#include "annloc/world/occupancy_grid.h"
#include "annloc/world/world.h"

namespace annloc {

// True when 'item' at its pose fits into 'grid': every point of the item
// (sampled every half cell over its bounding circle) and its centre lie on
// free cells, and those points keep 'clear' (m, >= 0) from blocking cells
// (FreeSpace clearance).
bool ItemFits(const Item& item, const OccupancyGrid& grid, double clear);

// A copy of 'spec' with item 'index' moved by 'shift' (m): the cells under
// its old pose cleared, the item drawn at the new pose, the other items
// drawn again (over cells the clearing freed where they overlapped); the
// source names the move. Assumes the item does not overlap walls (cleared
// cells under it are not restored). Throws InputError for a bad index.
WorldSpec MoveItem(const WorldSpec& spec, size_t index, const Eigen::Vector2d& shift);

}  // namespace annloc

#endif  // ANNLOC_SIM_ITEM_MOVES_H_
