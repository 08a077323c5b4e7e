#include "annloc/sensor/ray_caster.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "annloc/common/random.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

RayCasterOptions Options(bool skip) {
  RayCasterOptions o;
  o.skip_free_space = skip;
  return o;
}

// A 4 m x 4 m box at 5 cm with one-cell walls on the border: the free
// interior spans [0.05, 3.95] in x and y (grid frame).
OccupancyGrid Box(const Pose2D& origin = {}) {
  OccupancyGrid g(80, 80, 0.05, origin);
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

class RayCasterModeTest : public ::testing::TestWithParam<bool> {};

TEST_P(RayCasterModeTest, BoxWallsOnCellBoundariesAreExact) {
  const OccupancyGrid g = Box();
  const RayCaster caster(g, Options(GetParam()));
  Rng rng(11);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d p(Uniform(rng, 0.1, 3.9), Uniform(rng, 0.1, 3.9));
    const double a = Uniform(rng, -kPi, kPi);
    ASSERT_NEAR(caster.Cast(p, a, 10.0), BoxDistance(p, a), 1e-9)
        << "p=" << p.transpose() << " a=" << a;
  }
}

TEST_P(RayCasterModeTest, RotatedGridOriginIsExactToo) {
  // The same box, its grid rotated by 30 degrees and shifted in the map.
  const Pose2D origin{-1.0, 2.0, DegToRad(30)};
  const OccupancyGrid g = Box(origin);
  const RayCaster caster(g, Options(GetParam()));
  Rng rng(12);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector2d local(Uniform(rng, 0.1, 3.9), Uniform(rng, 0.1, 3.9));
    const double a = Uniform(rng, -kPi, kPi);
    ASSERT_NEAR(caster.Cast(origin * local, a + origin.theta, 10.0), BoxDistance(local, a), 1e-9);
  }
}

TEST_P(RayCasterModeTest, CircularRoomWithinOneCellDiagonal) {
  // Free inside a circle of radius 3 m (cell centres inside), walls outside.
  const double res = 0.05, radius = 3.0;
  const Eigen::Vector2d centre(3.5, 3.5);
  OccupancyGrid g(140, 140, res);
  for (int y = 0; y < 140; ++y) {
    for (int x = 0; x < 140; ++x) {
      if ((g.CellCenter({x, y}) - centre).norm() > radius) {
        g.Set({x, y}, CellState::kOccupied);
      }
    }
  }
  const RayCaster caster(g, Options(GetParam()));
  Rng rng(13);
  for (int i = 0; i < 2000; ++i) {
    // Origins within R/2 of the centre: incidence below 30 degrees, so the
    // raster error (half a diagonal across the wall) stays under a diagonal
    // along the ray.
    const double rho = 0.5 * radius * std::sqrt(UniformUnit(rng));
    const double phi = Uniform(rng, -kPi, kPi);
    const Eigen::Vector2d p = centre + rho * Eigen::Vector2d(std::cos(phi), std::sin(phi));
    const double a = Uniform(rng, -kPi, kPi);
    const Eigen::Vector2d u(std::cos(a), std::sin(a));
    // |p + t u - c| = R  =>  t = -b + sqrt(b^2 - (|p-c|^2 - R^2)).
    const double b = u.dot(p - centre);
    const double t = -b + std::sqrt(b * b - ((p - centre).squaredNorm() - radius * radius));
    ASSERT_NEAR(caster.Cast(p, a, 10.0), t, std::sqrt(2.0) * res)
        << "p=" << p.transpose() << " a=" << a;
  }
}

TEST_P(RayCasterModeTest, RotatedRectangleRoomWithinOneCellDiagonal) {
  // A 5 m x 3 m room rotated by 25 degrees, walls = cells whose centre is
  // outside it. Only rays meeting the wall within 60 degrees of its normal
  // are compared (along-ray error <= half diagonal / cos 60 = one diagonal).
  const double res = 0.05;
  const Pose2D room{3.5, 3.0, DegToRad(25)};
  const Eigen::Vector2d half(2.5, 1.5);
  OccupancyGrid g(140, 120, res);
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 140; ++x) {
      const Eigen::Vector2d l = room.inverse() * g.CellCenter({x, y});
      if (std::abs(l.x()) > half.x() || std::abs(l.y()) > half.y()) {
        g.Set({x, y}, CellState::kOccupied);
      }
    }
  }
  const RayCaster caster(g, Options(GetParam()));
  Rng rng(14);
  int compared = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector2d l(Uniform(rng, -2.0, 2.0), Uniform(rng, -1.0, 1.0));
    const double a_local = Uniform(rng, -kPi, kPi);
    const double ux = std::cos(a_local), uy = std::sin(a_local);
    // Exit distance through the box walls in the room frame, and the wall.
    const double tx = ux > 0 ? (half.x() - l.x()) / ux : ux < 0 ? (-half.x() - l.x()) / ux : 1e9;
    const double ty = uy > 0 ? (half.y() - l.y()) / uy : uy < 0 ? (-half.y() - l.y()) / uy : 1e9;
    const double t = std::min(tx, ty);
    const double cos_incidence = tx < ty ? std::abs(ux) : std::abs(uy);
    if (cos_incidence < 0.5) continue;
    // Skip hits within a cell of a corner, where the other wall interferes.
    const Eigen::Vector2d hit = l + t * Eigen::Vector2d(ux, uy);
    if (std::abs(std::abs(hit.x()) - half.x()) < 2 * res &&
        std::abs(std::abs(hit.y()) - half.y()) < 2 * res) {
      continue;
    }
    ++compared;
    ASSERT_NEAR(caster.Cast(room * l, a_local + room.theta, 10.0), t, std::sqrt(2.0) * res)
        << "local=" << l.transpose() << " a=" << a_local;
  }
  EXPECT_GT(compared, 1500);
}

TEST_P(RayCasterModeTest, DiagonalOneCellWallDoesNotLeak) {
  // Cells (i, i) only: neighbours touch at corners. Rays from above the
  // wall must stop at it, including rays aimed exactly through the corners.
  // A power-of-two resolution keeps the corner-aimed rays exact in binary.
  const int n = 60;
  const double res = 0.25;
  OccupancyGrid g(n, n, res);
  for (int i = 0; i < n; ++i) g.Set({i, i}, CellState::kOccupied);
  const RayCaster caster(g, Options(GetParam()));
  const double s = 1.0 / std::sqrt(2.0);
  for (int k = 5; k < n - 5; ++k) {
    for (double back : {0.5, 1.0, 3.0, 10.0, 20.0}) {
      // Start 'back' cells up-left of the corner (k, k), heading (1, -1).
      const Eigen::Vector2d corner(k * res, k * res);
      const Eigen::Vector2d p = corner + back * res * Eigen::Vector2d(-1, 1);
      if (!g.Contains(g.WorldToCell(p))) continue;
      const double r = caster.CastDir(p, s, -s, 50.0);
      ASSERT_LE(r, back * res * std::sqrt(2.0) + 1e-9) << "k=" << k << " back=" << back;
    }
  }
  Rng rng(15);
  for (int i = 0; i < 5000; ++i) {
    const double x = Uniform(rng, 0.0, n * res);
    const double y = Uniform(rng, 0.0, n * res);
    if (y < x + 2 * res) continue;  // Keep strictly above the wall.
    const double a = Uniform(rng, -kPi, kPi);
    const Eigen::Vector2d u(std::cos(a), std::sin(a));
    const double r = caster.CastDir({x, y}, u.x(), u.y(), 50.0);
    if (r >= 50.0) continue;  // Left the grid through its border.
    const Eigen::Vector2d hit = Eigen::Vector2d(x, y) + r * u;
    // The hit lies on the boundary of a wall cell, never beyond the wall.
    ASSERT_GE(hit.y() - hit.x(), -res - 1e-9) << "x=" << x << " y=" << y << " a=" << a;
  }
}

TEST_P(RayCasterModeTest, MaxRangeAndLeavingTheGrid) {
  const OccupancyGrid g = Box();
  const RayCaster caster(g, Options(GetParam()));
  EXPECT_DOUBLE_EQ(caster.Cast({2.0, 2.0}, 0.0, 1.0), 1.0);
  OccupancyGrid open(10, 10, 0.1);
  const RayCaster open_caster(open, Options(GetParam()));
  EXPECT_DOUBLE_EQ(open_caster.Cast({0.5, 0.5}, 0.3, 5.0), 5.0);
  EXPECT_DOUBLE_EQ(open_caster.Cast({-0.5, 0.5}, 0.0, 5.0), 5.0);
  EXPECT_DOUBLE_EQ(open_caster.Cast({std::nan(""), 0.5}, 0.0, 5.0), 5.0);
  // Starting inside a wall reads zero.
  EXPECT_DOUBLE_EQ(caster.Cast({0.02, 2.0}, 0.0, 5.0), 0.0);
}

TEST_P(RayCasterModeTest, UnknownCellsFollowTheOption) {
  OccupancyGrid g(20, 1, 0.1);
  g.Set({10, 0}, CellState::kUnknown);
  RayCasterOptions block = Options(GetParam());
  EXPECT_NEAR(RayCaster(g, block).Cast({0.05, 0.05}, 0.0, 5.0), 0.95, 1e-9);
  RayCasterOptions pass = Options(GetParam());
  pass.unknown_is_occupied = false;
  EXPECT_DOUBLE_EQ(RayCaster(g, pass).Cast({0.05, 0.05}, 0.0, 5.0), 5.0);
}

std::string ModeName(const ::testing::TestParamInfo<bool>& param_info) {
  return param_info.param ? "Accelerated" : "Pure";
}
INSTANTIATE_TEST_SUITE_P(PureAndAccelerated, RayCasterModeTest, ::testing::Bool(), ModeName);

// Willow-like clutter: long walls, rooms with door gaps, random boxes,
// diagonal walls, isolated cells and unknown patches.
OccupancyGrid Clutter(Rng& rng, int w, int h) {
  OccupancyGrid g(w, h, 0.05, {0.3, -0.2, 0.1});
  auto set = [&](int x, int y, CellState s) {
    if (g.Contains({x, y})) g.Set({x, y}, s);
  };
  for (int i = 0; i < 25; ++i) {  // Walls with a door gap.
    const bool horizontal = UniformIndex(rng, 2) == 0;
    const int a = static_cast<int>(UniformIndex(rng, horizontal ? h : w));
    const int gap = static_cast<int>(UniformIndex(rng, horizontal ? w : h));
    for (int b = 0; b < (horizontal ? w : h); ++b) {
      if (std::abs(b - gap) < 10) continue;
      horizontal ? set(b, a, CellState::kOccupied) : set(a, b, CellState::kOccupied);
    }
  }
  for (int i = 0; i < 40; ++i) {  // Boxes.
    const int x0 = static_cast<int>(UniformIndex(rng, w));
    const int y0 = static_cast<int>(UniformIndex(rng, h));
    const int sx = 1 + static_cast<int>(UniformIndex(rng, 12));
    const int sy = 1 + static_cast<int>(UniformIndex(rng, 12));
    for (int y = y0; y < y0 + sy; ++y)
      for (int x = x0; x < x0 + sx; ++x) set(x, y, CellState::kOccupied);
  }
  for (int i = 0; i < 15; ++i) {  // Diagonal one-cell walls.
    const int x0 = static_cast<int>(UniformIndex(rng, w));
    const int y0 = static_cast<int>(UniformIndex(rng, h));
    const int dir = UniformIndex(rng, 2) == 0 ? 1 : -1;
    for (int k = 0; k < 60; ++k) set(x0 + k, y0 + dir * k, CellState::kOccupied);
  }
  for (int i = 0; i < 300; ++i) {  // Isolated cells.
    set(static_cast<int>(UniformIndex(rng, w)), static_cast<int>(UniformIndex(rng, h)),
        CellState::kOccupied);
  }
  for (int i = 0; i < 10; ++i) {  // Unknown patches.
    const int x0 = static_cast<int>(UniformIndex(rng, w));
    const int y0 = static_cast<int>(UniformIndex(rng, h));
    for (int y = y0; y < y0 + 8; ++y)
      for (int x = x0; x < x0 + 8; ++x) set(x, y, CellState::kUnknown);
  }
  return g;
}

TEST(RayCasterTest, AcceleratedEqualsPureTraversalInClutter) {
  Rng rng(16);
  for (int map = 0; map < 3; ++map) {
    const OccupancyGrid g = Clutter(rng, 300 + 50 * map, 260);
    for (bool unknown_blocks : {true, false}) {
      RayCasterOptions o;
      o.unknown_is_occupied = unknown_blocks;
      const RayCaster caster(g, o);
      const Eigen::Vector2d lo = g.MinCorner() - Eigen::Vector2d(0.5, 0.5);
      const Eigen::Vector2d hi = g.MaxCorner() + Eigen::Vector2d(0.5, 0.5);
      int hits = 0;
      for (int i = 0; i < 20000; ++i) {
        const Eigen::Vector2d p(Uniform(rng, lo.x(), hi.x()), Uniform(rng, lo.y(), hi.y()));
        const double a = Uniform(rng, -kPi, kPi);
        const double max_range = Uniform(rng, 0.5, 30.0);
        const double fast = caster.CastDir(p, std::cos(a), std::sin(a), max_range);
        const double pure = caster.CastDirTraversal(p, std::cos(a), std::sin(a), max_range);
        ASSERT_NEAR(fast, pure, 1e-9)
            << "map " << map << " p=" << p.transpose() << " a=" << a << " max=" << max_range;
        hits += pure < max_range;
      }
      EXPECT_GT(hits, 5000);
    }
  }
}

TEST(RayCasterTest, AcceleratedEqualsPureTraversalInALargeOpenHall) {
  // Clearances of well over 64 cells, so the free-space jumps are taken
  // (the built-in worlds are too small for them): a 24 m x 20 m hall at
  // 2 cm with a few boxes and pillars, rotated grid origin.
  Rng rng(18);
  const int w = 1200, h = 1000;
  OccupancyGrid g(w, h, 0.02, {-3.0, 1.0, -0.2});
  for (int x = 0; x < w; ++x) {
    g.Set({x, 0}, CellState::kOccupied);
    g.Set({x, h - 1}, CellState::kOccupied);
  }
  for (int y = 0; y < h; ++y) {
    g.Set({0, y}, CellState::kOccupied);
    g.Set({w - 1, y}, CellState::kOccupied);
  }
  for (int i = 0; i < 12; ++i) {
    const int x0 = static_cast<int>(UniformIndex(rng, w - 60));
    const int y0 = static_cast<int>(UniformIndex(rng, h - 60));
    const int sx = 1 + static_cast<int>(UniformIndex(rng, 50));
    const int sy = 1 + static_cast<int>(UniformIndex(rng, 50));
    for (int y = y0; y < y0 + sy; ++y)
      for (int x = x0; x < x0 + sx; ++x) g.Set({x, y}, CellState::kOccupied);
  }
  const RayCaster caster(g);
  int open_cells = 0;
  for (int y = 0; y < h; y += 10)
    for (int x = 0; x < w; x += 10) open_cells += caster.ClearanceCells(x, y) >= 100;
  ASSERT_GT(open_cells, 500);
  const Eigen::Vector2d lo = g.MinCorner(), hi = g.MaxCorner();
  int hits = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector2d p(Uniform(rng, lo.x(), hi.x()), Uniform(rng, lo.y(), hi.y()));
    const double a = Uniform(rng, -kPi, kPi);
    const double max_range = Uniform(rng, 1.0, 40.0);
    const double fast = caster.CastDir(p, std::cos(a), std::sin(a), max_range);
    const double pure = caster.CastDirTraversal(p, std::cos(a), std::sin(a), max_range);
    ASSERT_NEAR(fast, pure, 1e-9) << "p=" << p.transpose() << " a=" << a << " max=" << max_range;
    hits += pure < max_range;
  }
  EXPECT_GT(hits, 5000);
}

TEST(RayCasterTest, ClearanceIsTheExactGapBetweenCells) {
  // Brute force: smallest distance between the closed square of cell c and
  // any blocking square, in cells. The stored value is that, rounded down to
  // 1/8 cell.
  Rng rng(17);
  OccupancyGrid g(23, 17, 0.1);
  for (int i = 0; i < 12; ++i) {
    g.Set({static_cast<int>(UniformIndex(rng, 23)), static_cast<int>(UniformIndex(rng, 17))},
          CellState::kOccupied);
  }
  const RayCaster caster(g);
  for (int y = 0; y < g.height(); ++y) {
    for (int x = 0; x < g.width(); ++x) {
      double best = 1e9;
      for (int j = 0; j < g.height(); ++j) {
        for (int i = 0; i < g.width(); ++i) {
          if (!caster.IsBlocking(i, j)) continue;
          const double gx = std::max(0, std::abs(i - x) - 1);
          const double gy = std::max(0, std::abs(j - y) - 1);
          best = std::min(best, std::hypot(gx, gy));
        }
      }
      ASSERT_LE(caster.ClearanceCells(x, y), best) << x << "," << y;
      ASSERT_GT(caster.ClearanceCells(x, y), best - 0.125) << x << "," << y;
    }
  }
}

// Regression: a ray that starts exactly on a cell corner with a direction a
// hair off an axis, in open space wide enough for free-space jumps, once
// jumped from the same place forever. It must end, and equal the reference.
TEST(RayCasterTest, RayOnCellBoundaryNearlyAlongAnAxisTerminates) {
  const double res = 1.0 / 32;  // exact in binary: the origin is on a corner
  OccupancyGrid g(640, 640, res);
  for (int i = 0; i < 640; ++i) {
    g.Set({i, 0}, CellState::kOccupied);
    g.Set({i, 639}, CellState::kOccupied);
    g.Set({0, i}, CellState::kOccupied);
    g.Set({639, i}, CellState::kOccupied);
  }
  const RayCaster caster(g);
  const Eigen::Vector2d origin(10.0, 10.0);
  for (const auto& [dx, dy] : std::vector<std::pair<double, double>>{
           {1.0, -5.55e-17}, {1.0, 5.55e-17}, {-5.55e-17, 1.0}, {-1.0, 5.55e-17}}) {
    const double r = caster.CastDir(origin, dx, dy, 30.0);
    EXPECT_NEAR(r, caster.CastDirTraversal(origin, dx, dy, 30.0), 1e-9);
    // The inner wall faces are 1 cell in from the border: 10 m - 1 cell away.
    EXPECT_NEAR(r, 10.0 - res, 1e-9) << dx << " " << dy;
  }
}

}  // namespace
}  // namespace annloc
