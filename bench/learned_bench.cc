// Per-scan cost of a localization model's methods (`annloc replay --model M
// --method sequence|ann`) beside an MCL update of the product's settings
// (ProductLocalizerOptions: KLD sampling between 2000 and 5000 particles, 60
// beams) on the same scans, in the same run.
//
// The goals: `sequence` <= 10 ms and `ann` <= 100 us per scan.
//
//   build/release/bench/learned_bench                     # a quick model
//   ANNLOC_BENCH_MODEL=models/csail build/release/bench/learned_bench
//
// With ANNLOC_BENCH_MODEL (a model directory of `annloc train` that holds
// its map) the benchmark reads that model and simulates its laser in its
// map; without it, it trains a quick model (ModelTrainingOptions::Quick) on
// a 20 m x 12 m office floor with a 181-beam SICK. The scans are simulated
// along a path through the free space, 0.1 m and 0.2 s apart.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "annloc/io/model_io.h"
#include "annloc/learned/localization_model.h"
#include "annloc/learned/responsible_nets.h"
#include "annloc/localization/mcl.h"
#include "annloc/sensor/laser.h"
#include "annloc/sensor/ray_caster.h"
#include "annloc/world/distance_map.h"
#include "annloc/world/world.h"
#include "bench/bench_util.h"

namespace annloc {
namespace {

// A walled 'w' x 'h' m floor at 0.05 m with a fixed, seeded set of boxes.
OccupancyGrid Floor(double w, double h) {
  const double res = 0.05;
  const int cw = static_cast<int>(w / res), ch = static_cast<int>(h / res);
  OccupancyGrid g(cw, ch, res);
  for (int x = 0; x < cw; ++x) {
    for (int y = 0; y < ch; ++y) {
      const bool wall = x == 0 || y == 0 || x == cw - 1 || y == ch - 1;
      g.Set({x, y}, wall ? CellState::kOccupied : CellState::kFree);
    }
  }
  Rng rng(42);
  std::vector<Item> items;
  for (int i = 0; i < static_cast<int>(w * h / 8.0); ++i) {
    Item it;
    it.pose = {Uniform(rng, 1.0, w - 1.0), Uniform(rng, 1.0, h - 1.0), Uniform(rng, -kPi, kPi)};
    it.size = {Uniform(rng, 0.2, 1.5), Uniform(rng, 0.2, 0.6)};
    items.push_back(it);
  }
  return DrawItems(g, items);
}

struct Fixture {
  LocalizationModel model;
  OccupancyGrid grid;
  std::vector<Pose2D> path;
  std::vector<LaserScan> scans;

  Fixture() {
    if (const char* dir = std::getenv("ANNLOC_BENCH_MODEL")) {
      io::LoadedModel loaded = io::ReadModel(dir);
      if (!loaded.map) throw InputError(std::string(dir) + ": the model holds no map");
      model = std::move(loaded.model);
      grid = std::move(*loaded.map);
    } else {
      grid = Floor(20.0, 12.0);
      ModelTrainingOptions o = ModelTrainingOptions::Quick();
      o.threads = 2;
      model = TrainModel(grid, ModelLaserPreset("sick-lms-1deg"), o, "bench floor");
    }
    // A path through the free space at least 0.4 m from any obstacle:
    // forward 0.1 m per scan, turning where the way is blocked.
    const DistanceMap clearance(grid, 1.0, true);
    const auto clear = [&](const Eigen::Vector2d& p) {
      return grid.IsFreeAt(p) && clearance.At(grid.WorldToCell(p)) >= 0.4;
    };
    Rng rng(5);
    Pose2D p;
    do {
      p = {Uniform(rng, grid.origin().x, grid.origin().x + grid.width() * grid.resolution()),
           Uniform(rng, grid.origin().y, grid.origin().y + grid.height() * grid.resolution()),
           Uniform(rng, -kPi, kPi)};
    } while (!clear(p.translation()));
    while (path.size() < 200) {
      const Pose2D next = p * Pose2D{0.1, 0.0, 0.02};
      if (clear(next.translation())) {
        p = next;
        path.push_back(p);
      } else {
        p.theta += Uniform(rng, 0.5, 2.5);
      }
    }
    const RayCaster caster(grid);
    const Laser laser(model.laser);
    for (const Pose2D& q : path) scans.push_back(laser.Scan(caster, q, &rng));
  }
};

const Fixture& Get() {
  static const Fixture* f = new Fixture();
  return *f;
}

void Counters(benchmark::State& state) {
  state.counters["beams"] = Get().model.laser.beams;
  state.counters["load"] = bench::LoadAverage();
}

// The sequence vote with its range-profile check and the answer refined on
// the map (--method sequence).
void BM_ModelSequenceUpdate(benchmark::State& state) {
  const Fixture& f = Get();
  SequenceLocalizer loc(f.model, &f.grid);
  loc.ResetGlobal();
  size_t i = 0;
  for (auto _ : state) {
    loc.SetTime(0.2 * static_cast<double>(i));
    benchmark::DoNotOptimize(loc.Update({}, f.scans[i % f.scans.size()]));
    ++i;
  }
  Counters(state);
}
BENCHMARK(BM_ModelSequenceUpdate)->Unit(benchmark::kMillisecond);

// The per-scan ensemble (--method ann).
void BM_ModelAnnEstimate(benchmark::State& state) {
  const Fixture& f = Get();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        EstimateByEnsemble(f.model.members, f.scans[i % f.scans.size()].ranges));
    ++i;
  }
  Counters(state);
}
BENCHMARK(BM_ModelAnnEstimate)->Unit(benchmark::kMicrosecond);

// The peer: an MCL update of the product's settings, tracking along the
// same path (--method mcl --scenario tracking).
void BM_ModelMclUpdate(benchmark::State& state) {
  const Fixture& f = Get();
  MclLocalizer mcl(f.grid, f.model.laser, ProductLocalizerOptions().mcl);
  mcl.Reset(f.path.front(), Eigen::Vector3d(0.01, 0.01, 0.01).asDiagonal());
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i % f.path.size();
    if (k == 0) mcl.Reset(f.path.front(), Eigen::Vector3d(0.01, 0.01, 0.01).asDiagonal());
    const Pose2D& prev = f.path[k == 0 ? 0 : k - 1];
    benchmark::DoNotOptimize(mcl.Update({prev, f.path[k]}, f.scans[k]));
    ++i;
  }
  Counters(state);
}
BENCHMARK(BM_ModelMclUpdate)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace annloc

BENCHMARK_MAIN();
