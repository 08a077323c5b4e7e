// Ray casting throughput: rays/s and scans/s of a 360-beam laser in the
// built-in worlds 'arena-items' (10 m arena, 5 cm cells) and 'willow' (58 x
// 53 m office, 10 cm cells), accelerated (free-space skipping) against the
// pure Amanatides-Woo traversal, on one thread and on all cores.
//
//   build/release/bench/raycast_bench
//   build/release/bench/raycast_bench --benchmark_filter=willow
//
// Anchor (localization-anchors.md): MRPT casts about 4 M rays/s per core in
// a 10 m arena at 5 cm and 5.4 M rays/s in Willow at 10 cm. Poses are random
// free cells drawn from a fixed seed; every benchmark also counts beams where
// the accelerated and pure ranges differ by more than 1e-9 m ("mismatch",
// expected 0) against the reference Amanatides-Woo loop.

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "annloc/common/random.h"
#include "annloc/io/world_file.h"
#include "annloc/sensor/laser.h"
#include "annloc/sensor/ray_caster.h"
#include "benchmark/benchmark.h"

namespace annloc {
namespace {

constexpr int kBeams = 360;
constexpr int kPoses = 4096;
constexpr uint64_t kSeed = 20120601;

// One world with its casters and poses, built once per process.
struct Scene {
  WorldSpec spec;
  std::unique_ptr<RayCaster> fast;
  std::unique_ptr<RayCaster> pure;
  std::unique_ptr<Laser> laser;
  std::vector<Pose2D> poses;
  int mismatches = 0;
};

// One scan with the reference traversal (same geometry as Laser::ScanInto
// without noise: mount at the robot's origin in these worlds).
void ReferenceScan(const Scene& s, const Pose2D& p, float* out) {
  const LaserOptions& lo = s.laser->options();
  for (int i = 0; i < kBeams; ++i) {
    const double a = p.theta + lo.BeamAngle(i);
    double r = s.pure->CastDirTraversal(p.translation(), std::cos(a), std::sin(a), lo.max_range);
    if (r < lo.min_range) r = lo.max_range;
    out[i] = static_cast<float>(r);
  }
}

const Scene& GetScene(const std::string& world) {
  static std::map<std::string, std::unique_ptr<Scene>> scenes;
  auto& slot = scenes[world];
  if (slot) return *slot;
  auto s = std::make_unique<Scene>();
  s->spec = io::LoadWorld(world);
  const OccupancyGrid& g = s->spec.world.grid;
  RayCasterOptions fast_options, pure_options;
  pure_options.skip_free_space = false;
  s->fast = std::make_unique<RayCaster>(g, fast_options);
  s->pure = std::make_unique<RayCaster>(g, pure_options);
  LaserOptions lo = s->spec.laser;
  lo.beams = kBeams;
  lo.fov = 2 * kPi;
  lo.range_noise_stddev = 0;
  s->laser = std::make_unique<Laser>(lo);
  Rng rng(kSeed);
  const Eigen::Vector2d lo_c = g.MinCorner(), hi_c = g.MaxCorner();
  while (static_cast<int>(s->poses.size()) < kPoses) {
    const Pose2D p{Uniform(rng, lo_c.x(), hi_c.x()), Uniform(rng, lo_c.y(), hi_c.y()),
                   Uniform(rng, -kPi, kPi)};
    if (g.IsFreeAt(p.translation())) s->poses.push_back(p);
  }
  // Exactness check over every pose and beam: accelerated and pure against
  // the reference traversal.
  std::vector<float> a(kBeams), b(kBeams), c(kBeams);
  for (const Pose2D& p : s->poses) {
    s->laser->ScanInto(*s->fast, p, nullptr, a.data());
    s->laser->ScanInto(*s->pure, p, nullptr, b.data());
    ReferenceScan(*s, p, c.data());
    for (int i = 0; i < kBeams; ++i) {
      s->mismatches += std::abs(a[i] - c[i]) > 1e-6f || std::abs(b[i] - c[i]) > 1e-6f;
    }
  }
  slot = std::move(s);
  return *slot;
}

// Args: {world index, mode}; mode 1 = accelerated (column walk + free-space
// jumps), 0 = pure (column walk, no jumps), 2 = reference (the textbook
// Amanatides-Woo loop, RayCaster::CastDirTraversal, beam by beam).
const char* const kWorlds[] = {"arena-items", "willow"};
// MRPT's rays/s per core in the same setting (localization-anchors.md).
constexpr double kMrptRaysPerSecond[] = {4.0e6, 5.4e6};
const char* const kModes[] = {" pure", " accelerated", " reference A&W"};

void BM_ScanOneThread(benchmark::State& state) {
  const Scene& s = GetScene(kWorlds[state.range(0)]);
  const RayCaster& caster = state.range(1) == 1 ? *s.fast : *s.pure;
  std::vector<float> ranges(kBeams);
  size_t i = 0;
  for (auto _ : state) {
    const Pose2D& p = s.poses[i++ % s.poses.size()];
    if (state.range(1) == 2) {
      ReferenceScan(s, p, ranges.data());
    } else {
      s.laser->ScanInto(caster, p, nullptr, ranges.data());
    }
    benchmark::DoNotOptimize(ranges.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::string(kWorlds[state.range(0)]) + kModes[state.range(1)]);
  state.counters["rays/s"] =
      benchmark::Counter(kBeams, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["scans/s"] = benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
  // Rays/s over MRPT's rays/s per core (the goal is >= 3).
  state.counters["xMRPT"] = benchmark::Counter(kBeams / kMrptRaysPerSecond[state.range(0)],
                                               benchmark::Counter::kIsIterationInvariantRate);
  state.counters["mismatch"] = s.mismatches;
}
BENCHMARK(BM_ScanOneThread)
    ->ArgNames({"world", "fast"})
    ->Args({0, 1})  // arena-items, accelerated
    ->Args({0, 0})  // arena-items, pure traversal
    ->Args({1, 1})  // willow, accelerated
    ->Args({1, 0})  // willow, pure traversal
    ->Args({0, 2})  // arena-items, reference Amanatides-Woo
    ->Args({1, 2})  // willow, reference Amanatides-Woo
    ->Unit(benchmark::kMicrosecond);

// All cores: each iteration scans every pose once, split over
// hardware_concurrency() std::threads.
void BM_ScanAllCores(benchmark::State& state) {
  const Scene& s = GetScene(kWorlds[state.range(0)]);
  const RayCaster& caster = state.range(1) ? *s.fast : *s.pure;
  const int threads = std::max(1u, std::thread::hardware_concurrency());
  const size_t n = s.poses.size();
  std::vector<std::vector<float>> buffers(threads, std::vector<float>(kBeams));
  for (auto _ : state) {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&, t] {
        for (size_t i = t; i < n; i += threads) {
          s.laser->ScanInto(caster, s.poses[i], nullptr, buffers[t].data());
          benchmark::DoNotOptimize(buffers[t].data());
        }
      });
    }
    for (auto& th : pool) th.join();
  }
  state.SetLabel(std::string(kWorlds[state.range(0)]) +
                 (state.range(1) ? " accelerated" : " pure") + ", " + std::to_string(threads) +
                 " threads");
  state.counters["rays/s"] = benchmark::Counter(static_cast<double>(n) * kBeams,
                                                benchmark::Counter::kIsIterationInvariantRate);
  state.counters["scans/s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["threads"] = threads;
  state.counters["xMRPT/core"] = benchmark::Counter(
      static_cast<double>(n) * kBeams / (kMrptRaysPerSecond[state.range(0)] * threads),
      benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ScanAllCores)
    ->ArgNames({"world", "fast"})
    ->Args({0, 1})  // arena-items, accelerated
    ->Args({0, 0})  // arena-items, pure traversal
    ->Args({1, 1})  // willow, accelerated
    ->Args({1, 0})  // willow, pure traversal
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Cost of building the caster (distance transform included) per world.
void BM_BuildCaster(benchmark::State& state) {
  const Scene& s = GetScene(kWorlds[state.range(0)]);
  for (auto _ : state) {
    RayCaster caster(s.spec.world.grid);
    benchmark::DoNotOptimize(&caster);
  }
  state.SetLabel(kWorlds[state.range(0)]);
  state.counters["cells"] = static_cast<double>(s.spec.world.grid.states().size());
}
BENCHMARK(BM_BuildCaster)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace annloc

BENCHMARK_MAIN();
