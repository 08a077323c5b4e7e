#include "annloc/planning/astar.h"

#include <cmath>
#include <limits>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;

PlannerOptions PointRobot() {
  PlannerOptions o;
  o.robot_radius = 0.0;
  return o;
}

// Brute force: Bellman-Ford relaxation of the same 8-connected graph (same
// corner rule) until nothing changes; cost in cells.
std::vector<double> BruteForceCost(const GridPlanner& p, const CellIndex& goal) {
  const int w = p.width(), h = p.height();
  std::vector<double> d(static_cast<size_t>(w) * h, std::numeric_limits<double>::infinity());
  d[static_cast<size_t>(goal.y) * w + goal.x] = 0;
  bool changed = true;
  while (changed) {
    changed = false;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        if (!p.IsTraversable({x, y})) continue;
        for (int m = 0; m < 8; ++m) {
          const int nx = x + kMoveDx[m], ny = y + kMoveDy[m];
          if (!p.IsTraversable({nx, ny})) continue;
          if (m % 2 == 1 && (!p.IsTraversable({nx, y}) || !p.IsTraversable({x, ny}))) continue;
          const double c = d[static_cast<size_t>(ny) * w + nx] + (m % 2 ? kSqrt2 : 1.0);
          double& here = d[static_cast<size_t>(y) * w + x];
          if (c < here - 1e-12) {
            here = c;
            changed = true;
          }
        }
      }
    }
  }
  return d;
}

OccupancyGrid RandomGrid(int w, int h, double density, uint64_t seed) {
  Rng rng(seed);
  OccupancyGrid g(w, h, 0.1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (UniformUnit(rng) < density) g.Set({x, y}, CellState::kOccupied);
  return g;
}

void ExpectValidPath(const GridPlanner& p, const Plan& plan, const CellIndex& s) {
  ASSERT_TRUE(plan.ok());
  ASSERT_FALSE(plan.cells.empty());
  EXPECT_EQ(plan.cells.front(), s);
  double len = 0.0;
  for (size_t i = 0; i < plan.cells.size(); ++i) {
    EXPECT_TRUE(p.IsTraversable(plan.cells[i]));
    if (i == 0) continue;
    const int dx = plan.cells[i].x - plan.cells[i - 1].x;
    const int dy = plan.cells[i].y - plan.cells[i - 1].y;
    ASSERT_LE(std::abs(dx), 1);
    ASSERT_LE(std::abs(dy), 1);
    ASSERT_TRUE(dx != 0 || dy != 0);
    len += (dx != 0 && dy != 0 ? kSqrt2 : 1.0) * p.resolution();
  }
  EXPECT_NEAR(len, plan.length_m, 1e-9);
  EXPECT_EQ(plan.path.size(), plan.cells.size());
}

TEST(AStarTest, HandComputedLengthOnAnEmptyGrid) {
  const OccupancyGrid grid(10, 10, 0.1);
  const GridPlanner p(grid, PointRobot());
  // (0, 0) -> (3, 5): 3 diagonal + 2 straight steps.
  const Plan plan = p.PlanPathCells({0, 0}, {3, 5});
  ExpectValidPath(p, plan, {0, 0});
  EXPECT_NEAR(plan.length_m, 0.1 * (3 * kSqrt2 + 2), 1e-12);
  EXPECT_EQ(plan.cells.back(), (CellIndex{3, 5}));
  // The octile heuristic is exact on an empty grid: only the path's cells
  // (plus ties) are expanded.
  EXPECT_LE(plan.expansions, 30u);
  // Map coordinates: cell centres.
  EXPECT_NEAR(plan.path.back().x(), 0.35, 1e-12);
  EXPECT_NEAR(plan.path.back().y(), 0.55, 1e-12);
  // Start == goal.
  const Plan zero = p.PlanPath({0.55, 0.55}, {0.52, 0.58});
  ASSERT_TRUE(zero.ok());
  EXPECT_EQ(zero.length_m, 0.0);
  EXPECT_EQ(zero.cells.size(), 1u);
}

TEST(AStarTest, OptimalAgainstBruteForceOnRandomGrids) {
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const OccupancyGrid grid = RandomGrid(24, 17, 0.25, seed);
    const GridPlanner p(grid, PointRobot());
    Rng rng(100 + seed);
    for (int trial = 0; trial < 6; ++trial) {
      const CellIndex s{static_cast<int>(UniformIndex(rng, 24)),
                        static_cast<int>(UniformIndex(rng, 17))};
      const CellIndex g{static_cast<int>(UniformIndex(rng, 24)),
                        static_cast<int>(UniformIndex(rng, 17))};
      const Plan plan = p.PlanPathCells(s, g);
      if (!p.IsTraversable(s)) {
        EXPECT_EQ(plan.status, PlanStatus::kStartBlocked);
        continue;
      }
      if (!p.IsTraversable(g)) {
        EXPECT_EQ(plan.status, PlanStatus::kGoalBlocked);
        continue;
      }
      const std::vector<double> d = BruteForceCost(p, g);
      const double want = d[static_cast<size_t>(s.y) * 24 + s.x];
      const CostToGo field = p.CostToGoal({g});
      if (!std::isfinite(want)) {
        EXPECT_EQ(plan.status, PlanStatus::kUnreachable) << seed;
        EXPECT_FALSE(field.Reachable(s));
        continue;
      }
      ExpectValidPath(p, plan, s);
      EXPECT_NEAR(plan.length_m, 0.1 * want, 1e-9) << seed << " " << trial;
      EXPECT_NEAR(field.At(s), 0.1 * want, 1e-5);
    }
  }
}

TEST(AStarTest, UnreachableBlockedAndOutside) {
  OccupancyGrid grid(20, 20, 0.1);
  // A closed box around (15, 15).
  for (int i = 12; i <= 18; ++i) {
    grid.Set({i, 12}, CellState::kOccupied);
    grid.Set({i, 18}, CellState::kOccupied);
    grid.Set({12, i}, CellState::kOccupied);
    grid.Set({18, i}, CellState::kOccupied);
  }
  const GridPlanner p(grid, PointRobot());
  EXPECT_EQ(p.PlanPathCells({2, 2}, {15, 15}).status, PlanStatus::kUnreachable);
  EXPECT_EQ(p.PlanPathCells({12, 14}, {2, 2}).status, PlanStatus::kStartBlocked);
  EXPECT_EQ(p.PlanPathCells({2, 2}, {18, 14}).status, PlanStatus::kGoalBlocked);
  EXPECT_EQ(p.PlanPathCells({-1, 2}, {3, 3}).status, PlanStatus::kStartOutsideMap);
  EXPECT_EQ(p.PlanPath({0.5, 0.5}, {5.0, 0.5}).status, PlanStatus::kGoalOutsideMap);
  EXPECT_EQ(PlanStatusName(PlanStatus::kUnreachable), "unreachable");
  // A diagonal gap between two occupied cells cannot be cut.
  OccupancyGrid corner(3, 3, 0.1);
  corner.Set({1, 0}, CellState::kOccupied);
  corner.Set({0, 1}, CellState::kOccupied);
  corner.Set({2, 1}, CellState::kOccupied);
  corner.Set({1, 2}, CellState::kOccupied);
  const GridPlanner q(corner, PointRobot());
  EXPECT_EQ(q.PlanPathCells({0, 0}, {1, 1}).status, PlanStatus::kUnreachable);
}

TEST(AStarTest, InflationByTheRobotRadius) {
  // A 4 m x 2 m room split by a wall at y = 1.0 with a 3-cell (0.3 m) gap at
  // x = 1.0..1.3. The gap's middle cell is 0.2 m from the wall cells'
  // centres: clearance 0.15 m.
  OccupancyGrid grid(40, 20, 0.1);
  for (int x = 0; x < 40; ++x) {
    if (x < 10 || x > 12) grid.Set({x, 10}, CellState::kOccupied);
  }
  PlannerOptions o;
  o.robot_radius = 0.1;
  const GridPlanner thin(grid, o);
  const Plan through = thin.PlanPath({1.15, 0.35}, {1.15, 1.65});
  ASSERT_TRUE(through.ok());
  for (const CellIndex& c : through.cells) {
    if (c.y == 10) {
      EXPECT_EQ(c.x, 11);  // only the middle of the gap
    }
  }
  EXPECT_NEAR(through.length_m, 1.3, 1e-9);
  o.robot_radius = 0.2;
  const GridPlanner fat(grid, o);
  EXPECT_EQ(fat.PlanPath({1.15, 0.35}, {1.15, 1.65}).status, PlanStatus::kUnreachable);
  // Cells next to a wall are not traversable for the fat robot.
  EXPECT_FALSE(fat.IsTraversable({20, 9}));
  EXPECT_FALSE(fat.IsTraversable({20, 8}));
  EXPECT_TRUE(fat.IsTraversable({20, 7}));  // 0.3 - 0.05 = 0.25 >= 0.2
  o.robot_radius = -1;
  EXPECT_THROW(GridPlanner(grid, o), InputError);
}

TEST(AStarTest, GoalSetsAndRooms) {
  const OccupancyGrid grid(30, 10, 0.1);
  const GridPlanner p(grid, PointRobot());
  // The nearer of two goals.
  const Plan plan = p.PlanToAny({5, 5}, {{25, 5}, {8, 5}, {-3, 0}});
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan.cells.back(), (CellIndex{8, 5}));
  EXPECT_NEAR(plan.length_m, 0.3, 1e-12);
  // A room polygon: x in [2.0, 2.5] m -> cells 20..24.
  Polygon room;
  room.vertices = {{2.0, 0.0}, {2.5, 0.0}, {2.5, 1.0}, {2.0, 1.0}};
  const std::vector<CellIndex> cells = p.CellsInPolygon(room);
  EXPECT_EQ(cells.size(), 50u);
  const Plan to_room = p.PlanToAny({5, 5}, cells);
  ASSERT_TRUE(to_room.ok());
  EXPECT_EQ(to_room.cells.back().x, 20);
  EXPECT_NEAR(to_room.length_m, 1.5, 1e-12);
  EXPECT_EQ(p.PlanToAny({5, 5}, {}).status, PlanStatus::kGoalBlocked);
}

TEST(CostToGoTest, NextMovesFollowOptimalPaths) {
  const OccupancyGrid grid = RandomGrid(20, 20, 0.2, 77);
  const GridPlanner p(grid, PointRobot());
  std::vector<CellIndex> goals;
  for (int y = 8; y <= 10; ++y)
    for (int x = 8; x <= 10; ++x)
      if (p.IsTraversable({x, y})) goals.push_back({x, y});
  ASSERT_FALSE(goals.empty());
  const CostToGo field = p.CostToGoal(goals);
  int reachable = 0;
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 20; ++x) {
      CellIndex c{x, y};
      if (!field.Reachable(c)) {
        EXPECT_EQ(field.NextMove(c), -1);
        continue;
      }
      ++reachable;
      // Following the moves reaches a goal with exactly the field's cost,
      // which equals A*'s length to the goal set.
      double len = 0.0;
      int steps = 0;
      for (int m = field.NextMove(c); m >= 0; m = field.NextMove(c)) {
        len += (m % 2 ? kSqrt2 : 1.0) * 0.1;
        c = {c.x + kMoveDx[m], c.y + kMoveDy[m]};
        ASSERT_TRUE(p.IsTraversable(c));
        ASSERT_LT(++steps, 400);
      }
      EXPECT_EQ(field.At(c), 0.0);
      EXPECT_NEAR(len, field.At({x, y}), 1e-5);
      EXPECT_NEAR(p.PlanToAny({x, y}, goals).length_m, field.At({x, y}), 1e-5);
    }
  }
  EXPECT_GT(reachable, 200);
}

TEST(CostToGoTest, ClearancePenaltyKeepsAwayFromWallsAndStaysConsistent) {
  // A 4 m x 3 m room (0.1 m cells) with a wall across x = 2 m and a 1.4 m
  // gap at its top: paths from the bottom-left hug the gap's lower jamb
  // unless clearance is rewarded.
  OccupancyGrid grid(40, 30, 0.1);
  for (int i = 0; i < 40; ++i) {
    grid.Set({i, 0}, CellState::kOccupied);
    grid.Set({i, 29}, CellState::kOccupied);
  }
  for (int j = 0; j < 30; ++j) {
    grid.Set({0, j}, CellState::kOccupied);
    grid.Set({39, j}, CellState::kOccupied);
    if (j < 15) grid.Set({20, j}, CellState::kOccupied);
  }
  const GridPlanner p(grid, PointRobot());
  EXPECT_NEAR(p.Clearance({5, 5}), 0.5 - 0.05, 1e-6);  // 5 cells to the walls' centres
  EXPECT_EQ(p.Clearance({20, 5}), 0.0);
  const std::vector<CellIndex> goal = {{35, 3}};
  const CostToGo plain = p.CostToGoal(goal);
  const CostToGo careful = p.CostToGoal(goal, {.preferred_m = 0.6, .weight = 5.0});
  EXPECT_TRUE(plain.step_weight.empty());
  // Weight 0 is the plain field.
  EXPECT_EQ(p.CostToGoal(goal, {.preferred_m = 0.6, .weight = 0.0}).cost, plain.cost);
  auto follow = [&](const CostToGo& f, CellIndex c, double* min_clearance, double* weighted) {
    *min_clearance = 1e9;
    *weighted = 0.0;
    int steps = 0;
    for (int m = f.NextMove(c); m >= 0; m = f.NextMove(c)) {
      const CellIndex n{c.x + kMoveDx[m], c.y + kMoveDy[m]};
      const double w =
          f.step_weight.empty()
              ? 1.0
              : 0.5 * (f.step_weight[c.y * f.width + c.x] + f.step_weight[n.y * f.width + n.x]);
      *weighted += (m % 2 ? kSqrt2 : 1.0) * 0.1 * w;
      c = n;
      if (c.x == 20) *min_clearance = std::min(*min_clearance, p.Clearance(c));  // in the gap
      EXPECT_LT(++steps, 400);
    }
    return c;
  };
  double clear_plain, clear_careful, w_plain, w_careful;
  EXPECT_EQ(follow(plain, {3, 3}, &clear_plain, &w_plain), goal[0]);
  EXPECT_EQ(follow(careful, {3, 3}, &clear_careful, &w_careful), goal[0]);
  // Both fields are consistent with their own next moves ...
  EXPECT_NEAR(w_plain, plain.At({3, 3}), 1e-4);
  EXPECT_NEAR(w_careful, careful.At({3, 3}), 1e-4);
  // ... and the penalised one keeps more clearance in the gap (0.65 m in
  // its middle) at the price of a longer cost.
  EXPECT_LT(clear_plain, 0.2);
  EXPECT_GT(clear_careful, 0.5);
  EXPECT_GT(careful.At({3, 3}), plain.At({3, 3}));
  ClearancePenalty bad;
  bad.preferred_m = 0.0;
  EXPECT_THROW(p.CostToGoal(goal, bad), InputError);
}

}  // namespace
}  // namespace annloc
