#include "annloc/world/occupancy_grid.h"

#include "gtest/gtest.h"

namespace annloc {
namespace {

TEST(OccupancyGridTest, CellLookupWithoutRotation) {
  OccupancyGrid g(10, 5, 0.1, {1.0, 2.0, 0.0});
  EXPECT_EQ(g.WorldToCell({1.05, 2.05}), (CellIndex{0, 0}));
  EXPECT_EQ(g.WorldToCell({1.95, 2.45}), (CellIndex{9, 4}));
  EXPECT_FALSE(g.Contains(g.WorldToCell({0.99, 2.05})));
  const Eigen::Vector2d c = g.CellCenter({3, 2});
  EXPECT_NEAR(c.x(), 1.35, 1e-12);
  EXPECT_NEAR(c.y(), 2.25, 1e-12);
}

TEST(OccupancyGridTest, CellLookupWithRotatedOrigin) {
  // Origin rotated by +90 degrees: grid x runs along map +y.
  OccupancyGrid g(4, 4, 1.0, {0.0, 0.0, kPi / 2});
  EXPECT_EQ(g.WorldToCell({-0.5, 2.5}), (CellIndex{2, 0}));
  const Eigen::Vector2d c = g.CellCenter({2, 0});
  EXPECT_NEAR(c.x(), -0.5, 1e-12);
  EXPECT_NEAR(c.y(), 2.5, 1e-12);
  EXPECT_NEAR(g.MinCorner().x(), -4.0, 1e-12);
  EXPECT_NEAR(g.MaxCorner().y(), 4.0, 1e-12);
}

TEST(OccupancyGridTest, SetKeepsStateAndValue) {
  OccupancyGrid g(3, 3, 0.5, {}, CellState::kUnknown);
  EXPECT_EQ(g.CountState(CellState::kUnknown), 9);
  g.Set({1, 1}, CellState::kOccupied);
  EXPECT_TRUE(g.IsOccupied({1, 1}));
  EXPECT_EQ(g.value({1, 1}), 100);
  EXPECT_EQ(g.value({0, 0}), -1);
  EXPECT_FALSE(g.IsOccupied({5, 5}));
  EXPECT_FALSE(g.IsFree({-1, 0}));
}

}  // namespace
}  // namespace annloc
