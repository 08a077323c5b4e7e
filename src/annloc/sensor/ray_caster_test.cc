#include "annloc/sensor/ray_caster.h"

#include <cmath>

#include "annloc/common/random.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

// A 4 m x 4 m box at 5 cm with one-cell walls on the border: the free
// interior spans [0.05, 3.95] in x and y.
OccupancyGrid Box() {
  OccupancyGrid g(80, 80, 0.05);
  for (int i = 0; i < 80; ++i) {
    g.Set({i, 0}, CellState::kOccupied);
    g.Set({i, 79}, CellState::kOccupied);
    g.Set({0, i}, CellState::kOccupied);
    g.Set({79, i}, CellState::kOccupied);
  }
  return g;
}

// Analytic distance from p along angle a to the inner walls of Box().
double BoxDistance(const Eigen::Vector2d& p, double a) {
  const double lo = 0.05, hi = 3.95;
  const double dx = std::cos(a), dy = std::sin(a);
  double t = 1e9;
  if (dx > 1e-12) t = std::min(t, (hi - p.x()) / dx);
  if (dx < -1e-12) t = std::min(t, (lo - p.x()) / dx);
  if (dy > 1e-12) t = std::min(t, (hi - p.y()) / dy);
  if (dy < -1e-12) t = std::min(t, (lo - p.y()) / dy);
  return t;
}

TEST(RayCasterTest, BoxWallsOnCellBoundariesAreExact) {
  const OccupancyGrid g = Box();
  const RayCaster caster(g);
  Rng rng(11);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d p(Uniform(rng, 0.1, 3.9), Uniform(rng, 0.1, 3.9));
    const double a = Uniform(rng, -kPi, kPi);
    EXPECT_NEAR(caster.Cast(p, a, 10.0), BoxDistance(p, a), 1e-9)
        << "p=" << p.transpose() << " a=" << a;
  }
}

TEST(RayCasterTest, MaxRangeAndLeavingTheGrid) {
  const OccupancyGrid g = Box();
  const RayCaster caster(g);
  EXPECT_DOUBLE_EQ(caster.Cast({2.0, 2.0}, 0.0, 1.0), 1.0);
  OccupancyGrid open(10, 10, 0.1);
  const RayCaster open_caster(open);
  EXPECT_DOUBLE_EQ(open_caster.Cast({0.5, 0.5}, 0.3, 5.0), 5.0);
  // Starting inside a wall reads zero.
  EXPECT_DOUBLE_EQ(caster.Cast({0.02, 2.0}, 0.0, 5.0), 0.0);
}

TEST(RayCasterTest, UnknownCellsFollowTheOption) {
  OccupancyGrid g(20, 1, 0.1);
  g.Set({10, 0}, CellState::kUnknown);
  EXPECT_NEAR(RayCaster(g).Cast({0.05, 0.05}, 0.0, 5.0), 0.95, 1e-9);
  RayCasterOptions pass;
  pass.unknown_is_occupied = false;
  EXPECT_DOUBLE_EQ(RayCaster(g, pass).Cast({0.05, 0.05}, 0.0, 5.0), 5.0);
}

}  // namespace
}  // namespace annloc
