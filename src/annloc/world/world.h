#ifndef ANNLOC_WORLD_WORLD_H_
#define ANNLOC_WORLD_WORLD_H_

#include <optional>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "annloc/geometry/polygon.h"
#include "annloc/geometry/pose2d.h"
#include "annloc/world/occupancy_grid.h"

namespace annloc {

// An obstacle placed in the world and drawn into its grid.
struct Item {
  enum class Shape { kRectangle, kCircle };
  Shape shape = Shape::kRectangle;
  std::string name;
  // Centre and orientation in the map frame (m, rad).
  Pose2D pose;
  // Rectangle: full side lengths along the item's own x and y axes (m).
  Eigen::Vector2d size{0.5, 0.5};
  // Circle: radius (m).
  double radius = 0.25;

  // True when map point 'p' lies inside the item.
  bool Contains(const Eigen::Vector2d& p) const;
};

// A named place (a room, a corridor, a door zone) used as a label.
struct Room {
  std::string name;
  Polygon area;
  // Door zones are ambiguous by nature; experiments score them separately.
  bool is_door = false;
};

// The static world: the occupancy grid with every item drawn in, the items
// themselves (for rendering and for moving them) and the labelled rooms.
struct World {
  std::string name;
  OccupancyGrid grid;
  std::vector<Item> items;
  std::vector<Room> rooms;

  // Index into 'rooms' of the first non-door room containing 'p', if any.
  std::optional<int> RoomAt(const Eigen::Vector2d& p) const;
  // Index of a door zone containing 'p', if any.
  std::optional<int> DoorAt(const Eigen::Vector2d& p) const;
  // Names of the rooms that are not door zones, in order.
  std::vector<std::string> RoomNames() const;
};

// Marks every cell whose centre lies inside 'item' as occupied.
void DrawItem(const Item& item, OccupancyGrid* grid);

// Builds the grid of a world from a base grid and its items.
OccupancyGrid DrawItems(const OccupancyGrid& base, const std::vector<Item>& items);

}  // namespace annloc

#endif  // ANNLOC_WORLD_WORLD_H_
