#include "annloc/world/distance_map.h"

#include <cmath>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

// Which unknown cells are sources.
enum class Unknown { kNone, kSurface, kAll };

bool Known(const OccupancyGrid& g, int x, int y) {
  return x >= 0 && y >= 0 && x < g.width() && y < g.height() &&
         g.state(x, y) != CellState::kUnknown;
}

// Brute force: distance from the centre of (x, y) to the nearest source cell
// centre (occupied cells, and unknown ones as 'unknown' says; the surface:
// unknown cells with a known 8-neighbour), in metres, capped.
double BruteForce(const OccupancyGrid& g, int x, int y, double cap, Unknown unknown) {
  double best = cap;
  for (int j = 0; j < g.height(); ++j) {
    for (int i = 0; i < g.width(); ++i) {
      const CellState s = g.state(i, j);
      bool source = s == CellState::kOccupied;
      if (s == CellState::kUnknown && unknown != Unknown::kNone) {
        bool surface = unknown == Unknown::kAll;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) surface = surface || Known(g, i + dx, j + dy);
        }
        source = surface;
      }
      if (source) best = std::min(best, std::hypot(i - x, j - y) * g.resolution());
    }
  }
  return best;
}

TEST(DistanceMapTest, MatchesBruteForceOnRandomGrids) {
  Rng rng(7);
  for (int trial = 0; trial < 12; ++trial) {
    const int w = 5 + static_cast<int>(UniformIndex(rng, 30));
    const int h = 5 + static_cast<int>(UniformIndex(rng, 30));
    OccupancyGrid g(w, h, 0.1);
    const double density = Uniform(rng, 0.005, 0.2);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const double u = UniformUnit(rng);
        if (u < density)
          g.Set({x, y}, CellState::kOccupied);
        else if (u < 2 * density)
          g.Set({x, y}, CellState::kUnknown);
      }
    }
    for (bool unknown : {false, true}) {
      const double cap = 1.2;
      const DistanceMap dm(g, cap, unknown);
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          ASSERT_NEAR(dm.At({x, y}),
                      BruteForce(g, x, y, cap, unknown ? Unknown::kSurface : Unknown::kNone), 1e-6)
              << "trial " << trial << " cell " << x << "," << y;
          // A known cell reads as if every unknown cell were an obstacle.
          if (unknown && Known(g, x, y)) {
            ASSERT_NEAR(dm.At({x, y}), BruteForce(g, x, y, cap, Unknown::kAll), 1e-6)
                << "trial " << trial << " cell " << x << "," << y;
          }
        }
      }
    }
  }
}

TEST(DistanceMapTest, UnknownRegionIsSolidWithItsSurfaceAtZero) {
  // Columns 0-9 free, 10-29 unknown (the outside of a building).
  OccupancyGrid g(30, 10, 0.1);
  for (int y = 0; y < 10; ++y) {
    for (int x = 0; x < 30; ++x) g.Set({x, y}, x < 10 ? CellState::kFree : CellState::kUnknown);
  }
  const DistanceMap dm(g, 5.0, /*unknown_is_occupied=*/true);
  EXPECT_NEAR(dm.At({9, 5}), 0.1, 1e-6);   // free, next to the surface
  EXPECT_NEAR(dm.At({0, 5}), 1.0, 1e-6);   // free, 10 cells from it
  EXPECT_DOUBLE_EQ(dm.At({10, 5}), 0.0);   // the surface
  EXPECT_NEAR(dm.At({18, 5}), 0.8, 1e-6);  // 8 cells deep
  // Cells of the grid's border count as unknown outside: no surface there.
  EXPECT_NEAR(dm.At({29, 5}), 1.9, 1e-6);
  const DistanceMap amcl(g, 5.0, /*unknown_is_occupied=*/false);
  EXPECT_DOUBLE_EQ(amcl.At({18, 5}), 5.0);  // no obstacle at all
}

TEST(DistanceMapTest, SingleObstacleAndCapAndOutside) {
  OccupancyGrid g(50, 40, 0.05, {1.0, -2.0, 0.0});
  g.Set({10, 10}, CellState::kOccupied);
  const DistanceMap dm(g, 1.0);
  EXPECT_DOUBLE_EQ(dm.At({10, 10}), 0.0);
  EXPECT_NEAR(dm.At({13, 14}), 0.25, 1e-6);  // 3-4-5 triangle, 5 cells
  EXPECT_NEAR(dm.At({49, 39}), 1.0, 1e-12);  // beyond the cap
  EXPECT_DOUBLE_EQ(dm.At({-1, 0}), 1.0);
  EXPECT_DOUBLE_EQ(dm.At({0, 40}), 1.0);
  // Map point inside cell (13, 14): origin + (13.5, 14.5) cells.
  EXPECT_NEAR(dm.AtPoint({1.0 + 13.2 * 0.05, -2.0 + 14.7 * 0.05}), 0.25, 1e-6);
  EXPECT_DOUBLE_EQ(dm.AtPoint({0.0, 0.0}), 1.0);
  EXPECT_EQ(dm.data().size(), 50u * 40u);
  EXPECT_EQ(dm.ByteSize(), 50u * 40u * sizeof(float));
  EXPECT_DOUBLE_EQ(dm.max_distance(), 1.0);
}

TEST(DistanceMapTest, RotatedOriginLooksUpTheRightCell) {
  // Grid x runs along map +y.
  OccupancyGrid g(20, 20, 0.1, {0.0, 0.0, kPi / 2});
  g.Set({0, 0}, CellState::kOccupied);
  const DistanceMap dm(g, 5.0);
  // Cell (3, 4) has its centre at grid (0.35, 0.45) = map (-0.45, 0.35).
  EXPECT_NEAR(dm.AtPoint({-0.45, 0.35}), 0.5, 1e-6);
}

TEST(DistanceMapTest, EmptyOfObstaclesReadsMax) {
  OccupancyGrid g(8, 8, 0.5, {}, CellState::kUnknown);
  EXPECT_DOUBLE_EQ(DistanceMap(g, 3.0).At({4, 4}), 3.0);
  // All unknown: a solid block without a surface (no known cell to face).
  EXPECT_DOUBLE_EQ(DistanceMap(g, 3.0, true).At({4, 4}), 3.0);
  EXPECT_THROW(DistanceMap(g, 0.0), InputError);
  EXPECT_THROW(DistanceMap(g, std::nan("")), InputError);
}

}  // namespace
}  // namespace annloc
