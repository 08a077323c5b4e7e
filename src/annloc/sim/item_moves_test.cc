#include "annloc/sim/item_moves.h"

#include <gtest/gtest.h>

#include "annloc/common/error.h"
#include "annloc/sim/test_worlds.h"

namespace annloc {
namespace {

// The test arena with items: a 1 m box at (2.5, 2.5), a disc of radius
// 0.5 m at (7, 5.5), walls 0.1 m thick around 10 x 8 m.
TEST(ItemMovesTest, MoveItemRedrawsTheGrid) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, true);
  const Item& it = spec.world.items[0];
  const WorldSpec moved = MoveItem(spec, 0, {1.0, 0.0});
  const OccupancyGrid& g = moved.world.grid;
  EXPECT_TRUE(spec.world.grid.IsOccupied(spec.world.grid.WorldToCell(it.pose.translation())));
  EXPECT_FALSE(g.IsOccupied(g.WorldToCell(it.pose.translation() - Eigen::Vector2d(0.4, 0))));
  EXPECT_TRUE(g.IsOccupied(g.WorldToCell(it.pose.translation() + Eigen::Vector2d(1.0, 0))));
  EXPECT_NEAR(moved.world.items[0].pose.x, it.pose.x + 1.0, 1e-12);
  // The other item and the walls are where they were.
  EXPECT_TRUE(g.IsOccupied(g.WorldToCell({7.0, 5.5})));
  EXPECT_TRUE(g.IsOccupied(g.WorldToCell({0.05, 4.0})));
  EXPECT_NE(moved.source, spec.source);
  EXPECT_THROW(MoveItem(spec, 99, {0, 0}), InputError);
}

TEST(ItemMovesTest, ItemFitsOnlyOnFreeGroundWithClearance) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, true);
  // The box where it is overlaps its own cells: it does not fit there.
  Item box = spec.world.items[0];
  EXPECT_FALSE(ItemFits(box, spec.world.grid, 0.0));
  // In the open at (5, 4): the nearest blocking cells (the disc's edge,
  // about 1.3 m from the box's corner) are farther than 0.3 m.
  box.pose = {5.0, 4.0, 0.0};
  EXPECT_TRUE(ItemFits(box, spec.world.grid, 0.3));
  // Half a metre from the west wall (inner face at x = 0.1 m): the box's
  // west side at x = 0.6 m keeps 0.5 m, not 0.8 m.
  box.pose = {1.1, 4.0, 0.0};
  EXPECT_TRUE(ItemFits(box, spec.world.grid, 0.3));
  EXPECT_FALSE(ItemFits(box, spec.world.grid, 0.8));
  // Across the wall: not on free ground.
  box.pose = {0.3, 4.0, 0.0};
  EXPECT_FALSE(ItemFits(box, spec.world.grid, 0.0));
}

}  // namespace
}  // namespace annloc
