#include "annloc/sim/free_space.h"

#include <cmath>

#include "annloc/sim/test_worlds.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

TEST(FreeSpaceTest, ClearanceMatchesBruteForce) {
  const WorldSpec spec = sim_testing::MakeArena(4.0, 3.0, false, false, 0.1);
  OccupancyGrid g = spec.world.grid;
  g.Set({12, 9}, CellState::kOccupied);
  g.Set({30, 20}, CellState::kUnknown);
  const FreeSpace fs(g);
  for (int y = 0; y < g.height(); ++y) {
    for (int x = 0; x < g.width(); ++x) {
      double best = 1e9;
      if (g.state(x, y) != CellState::kFree) {
        best = 0;
      } else {
        // Nearest blocking cell centre, or the virtual wall just outside.
        for (int v = -1; v <= g.height(); ++v) {
          for (int u = -1; u <= g.width(); ++u) {
            const bool outside = u < 0 || v < 0 || u >= g.width() || v >= g.height();
            if (!outside && g.state(u, v) == CellState::kFree) continue;
            best = std::min(best, std::hypot(u - x, v - y) * 0.1 - 0.05);
          }
        }
      }
      ASSERT_NEAR(fs.Clearance({x, y}), best, 1e-5) << x << "," << y;
    }
  }
  EXPECT_EQ(fs.Clearance({-1, 0}), 0.0);
}

TEST(FreeSpaceTest, DiscTestIsExactNearAWall) {
  // Walls two cells (0.1 m) thick: the free region starts at x = 0.1 m.
  const WorldSpec spec = sim_testing::MakeArena(4.0, 3.0);
  const FreeSpace fs(spec.world.grid);
  EXPECT_TRUE(fs.DiscIsFree({0.1 + 0.2 + 1e-6, 1.5}, 0.2));
  EXPECT_FALSE(fs.DiscIsFree({0.1 + 0.2 - 1e-3, 1.5}, 0.2));
  // In the corner both walls count.
  EXPECT_FALSE(fs.DiscIsFree({0.1 + 0.25, 0.1 + 0.15}, 0.2));
  EXPECT_TRUE(fs.DiscIsFree({0.1 + 0.2 + 1e-6, 0.1 + 0.2 + 1e-6}, 0.2));
  // An isolated occupied cell: the disc touches its square, not its centre.
  OccupancyGrid g = spec.world.grid;
  g.Set({40, 30}, CellState::kOccupied);  // square [2.0, 2.05] x [1.5, 1.55]
  const FreeSpace fs2(g);
  EXPECT_FALSE(fs2.DiscIsFree({2.025, 1.55 + 0.2 - 1e-3}, 0.2));
  EXPECT_TRUE(fs2.DiscIsFree({2.025, 1.55 + 0.2 + 1e-3}, 0.2));
  // Diagonal: nearest point is the square's corner (2.05, 1.55).
  const double d = 0.2 / std::sqrt(2.0);
  EXPECT_FALSE(fs2.DiscIsFree({2.05 + d - 1e-3, 1.55 + d - 1e-3}, 0.2));
  EXPECT_TRUE(fs2.DiscIsFree({2.05 + d + 1e-3, 1.55 + d + 1e-3}, 0.2));
  EXPECT_TRUE(fs.DiscIsFree({2.0, 1.5}, 1.0));
  EXPECT_FALSE(fs.DiscIsFree({2.0, 1.5}, 1.5));
}

TEST(FreeSpaceTest, ComponentsDoNotCrossDiagonalPinches) {
  // A 2 x 2 m arena cut by a wall along its diagonal, one cell thick: the
  // free cells on either side touch only at the corners of wall cells, so
  // PlanPath cannot cross and neither may a component.
  const WorldSpec spec = sim_testing::MakeArena(2.0, 2.0, false, false, 0.1);
  OccupancyGrid g = spec.world.grid;
  for (int i = 0; i < g.width(); ++i) g.Set({i, i}, CellState::kOccupied);
  const FreeSpace fs(g);
  int count = 0;
  const std::vector<int> label = fs.Components(1e-3, &count);
  EXPECT_EQ(count, 2);
  const CellIndex below{15, 4}, above{4, 15};
  EXPECT_NE(label[g.Linear(below)], label[g.Linear(above)]);
  EXPECT_FALSE(fs.PlanPath(g.CellCenter(below), g.CellCenter(above), 1e-3).has_value());
  // Every cell of the largest component is reachable from every other.
  const std::vector<CellIndex> cells = fs.LargestComponent(1e-3);
  ASSERT_FALSE(cells.empty());
  EXPECT_TRUE(
      fs.PlanPath(g.CellCenter(cells.front()), g.CellCenter(cells.back()), 1e-3).has_value());
}

TEST(FreeSpaceTest, ComponentsAndPlanningAroundAWall) {
  // Two rooms joined by a 1 m door in a 1 m thick... (2-cell) wall.
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, false, true);
  const FreeSpace fs(spec.world.grid);
  int count = 0;
  fs.Components(0.3, &count);
  EXPECT_EQ(count, 1);  // the 1 m door lets a 0.3 m clearance through
  fs.Components(0.6, &count);
  EXPECT_EQ(count, 2);  // but not 0.6 m
  EXPECT_FALSE(fs.LargestComponent(0.3).empty());
  EXPECT_TRUE(fs.LargestComponent(50.0).empty());

  const Eigen::Vector2d a(2.0, 2.0), b(8.0, 2.0);
  EXPECT_FALSE(fs.SegmentIsClear(a, b, 0.3));
  const auto path = fs.PlanPath(a, b, 0.3);
  ASSERT_TRUE(path.has_value());
  ASSERT_GE(path->size(), 3u);
  EXPECT_EQ(path->front(), a);
  EXPECT_EQ(path->back(), b);
  for (size_t i = 0; i + 1 < path->size(); ++i) {
    EXPECT_TRUE(fs.SegmentIsClear((*path)[i], (*path)[i + 1], 0.3));
  }
  // With a clearance wider than the door there is no way through.
  EXPECT_FALSE(fs.PlanPath(a, b, 0.6).has_value());
}

}  // namespace
}  // namespace annloc
