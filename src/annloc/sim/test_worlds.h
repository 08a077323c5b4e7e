#ifndef ANNLOC_SIM_TEST_WORLDS_H_
#define ANNLOC_SIM_TEST_WORLDS_H_

// Small worlds built in code for the tests and benchmarks of the sim and io
// layers (no files needed). Header-only.

#include <string>

#include "annloc/sim/world_spec.h"

namespace annloc::sim_testing {

// A walled arena of width x height metres at 'res' m per cell, origin at
// (0, 0), walls two cells thick along the border. With 'items', a 1 x 1 m
// box centred at (2.5, 2.5) and a disc of radius 0.5 m at (7, 5.5) (when the
// arena is large enough). With 'rooms', a wall at x = width / 2 with a 1 m
// door gap centred at y = height / 2, rooms "west" and "east" and a door zone
// "door" over the gap.
inline WorldSpec MakeArena(double width = 10.0, double height = 8.0, bool items = false,
                           bool rooms = false, double res = 0.05) {
  WorldSpec spec;
  spec.source = "test-arena";
  World& w = spec.world;
  w.name = "test-arena";
  const int nx = static_cast<int>(width / res + 0.5);
  const int ny = static_cast<int>(height / res + 0.5);
  OccupancyGrid g(nx, ny, res);
  for (int x = 0; x < nx; ++x) {
    for (int t = 0; t < 2; ++t) {
      g.Set({x, t}, CellState::kOccupied);
      g.Set({x, ny - 1 - t}, CellState::kOccupied);
    }
  }
  for (int y = 0; y < ny; ++y) {
    for (int t = 0; t < 2; ++t) {
      g.Set({t, y}, CellState::kOccupied);
      g.Set({nx - 1 - t, y}, CellState::kOccupied);
    }
  }
  if (rooms) {
    const int wx = nx / 2;
    const double gap_lo = height / 2 - 0.5, gap_hi = height / 2 + 0.5;
    for (int y = 0; y < ny; ++y) {
      const double cy = (y + 0.5) * res;
      if (cy > gap_lo && cy < gap_hi) continue;
      g.Set({wx, y}, CellState::kOccupied);
      g.Set({wx + 1, y}, CellState::kOccupied);
    }
    const double mid = (wx + 1) * res;
    Room west{"west", {{{0, 0}, {mid, 0}, {mid, height}, {0, height}}}, false};
    Room east{"east", {{{mid, 0}, {width, 0}, {width, height}, {mid, height}}}, false};
    Room door{
        "door",
        {{{mid - 0.5, gap_lo}, {mid + 0.5, gap_lo}, {mid + 0.5, gap_hi}, {mid - 0.5, gap_hi}}},
        true};
    w.rooms = {west, east, door};
  }
  if (items) {
    Item box;
    box.name = "box";
    box.pose = {2.5, 2.5, 0.0};
    box.size = {1.0, 1.0};
    Item disc;
    disc.name = "disc";
    disc.shape = Item::Shape::kCircle;
    disc.pose = {std::min(7.0, width - 1.5), std::min(5.5, height - 1.5), 0.0};
    disc.radius = 0.5;
    w.items = {box, disc};
    g = DrawItems(g, w.items);
  }
  w.grid = std::move(g);
  return spec;
}

}  // namespace annloc::sim_testing

#endif  // ANNLOC_SIM_TEST_WORLDS_H_
