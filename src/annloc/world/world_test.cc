#include "annloc/world/world.h"

#include "gtest/gtest.h"

namespace annloc {
namespace {

TEST(WorldTest, DrawRotatedRectangleAndCircle) {
  OccupancyGrid base(100, 100, 0.05);
  Item rect;
  rect.pose = {2.5, 2.5, kPi / 4};
  rect.size = {1.0, 0.2};
  Item circle;
  circle.shape = Item::Shape::kCircle;
  circle.pose = {1.0, 4.0, 0};
  circle.radius = 0.3;
  const OccupancyGrid g = DrawItems(base, {rect, circle});
  EXPECT_TRUE(g.IsOccupied(g.WorldToCell({2.5, 2.5})));
  // Along the rotated long axis, 0.45 m from the centre: inside.
  EXPECT_TRUE(g.IsOccupied(g.WorldToCell({2.5 + 0.3, 2.5 + 0.3})));
  // Across the short axis, 0.2 m from the centre: outside.
  EXPECT_FALSE(g.IsOccupied(g.WorldToCell({2.5 + 0.14, 2.5 - 0.14})));
  EXPECT_TRUE(g.IsOccupied(g.WorldToCell({1.25, 4.0})));
  EXPECT_FALSE(g.IsOccupied(g.WorldToCell({1.35, 4.0})));
  // Cells of a disc of radius 0.3 m at 5 cm: area pi*0.09 / 0.0025 = 113.
  const int occupied = g.CountState(CellState::kOccupied);
  const int rect_cells = static_cast<int>(1.0 * 0.2 / 0.0025);
  EXPECT_NEAR(occupied, 113 + rect_cells, 15);
}

TEST(WorldTest, RoomLookupSkipsDoors) {
  World w;
  w.rooms.push_back({"door", Polygon{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}}, true});
  w.rooms.push_back({"kitchen", Polygon{{{0, 0}, {4, 0}, {4, 4}, {0, 4}}}, false});
  EXPECT_EQ(w.RoomAt({0.5, 0.5}), 1);
  EXPECT_EQ(w.DoorAt({0.5, 0.5}), 0);
  EXPECT_FALSE(w.RoomAt({5, 5}).has_value());
  EXPECT_EQ(w.RoomNames(), std::vector<std::string>{"kitchen"});
}

}  // namespace
}  // namespace annloc
