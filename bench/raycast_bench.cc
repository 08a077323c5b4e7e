// Ray casting throughput: rays/s and scans/s of a 360-beam laser in the
// built-in worlds 'arena-items' (10 m arena, 5 cm cells) and 'willow' (58 x
// 53 m office, 10 cm cells) and in a map built from a real log (MIT CSAIL,
// data/mit-csail/csail-corrected.log.gz, known-pose mapping at 5 cm):
// accelerated (free-space skipping) against the pure Amanatides-Woo
// traversal, on one thread and on all cores, and against MRPT's
// COccupancyGridMap2D::laserScanSimulator on the same grid, poses and beams
// when the build found MRPT (libmrpt-dev, a benchmark-only peer).
//
//   build/release/bench/raycast_bench
//   build/release/bench/raycast_bench --benchmark_filter=willow
//
// Poses are random free cells drawn from a fixed seed. Every annloc row
// counts beams where the accelerated and pure ranges differ by more than
// 1e-6 m from the reference Amanatides-Woo loop ("mismatch", expected 0:
// exact). MRPT steps along the beam (about 0.8 cell) and is not exact: its
// rows report the mean and 99th-percentile absolute error against the
// exact distance (m) at its own beam angles, which are made the same as
// annloc's. After the benchmarks one "ratio:" line per world gives annloc's
// accelerated single-thread rays/s over MRPT's (medians over repetitions).

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "annloc/common/random.h"
#include "annloc/io/carmen.h"
#include "annloc/io/posed_scans.h"
#include "annloc/io/world_file.h"
#include "annloc/learned/known_pose_mapper.h"
#include "annloc/sensor/laser.h"
#include "annloc/sensor/ray_caster.h"
#include "annloc/source_dir.h"
#include "bench/bench_util.h"
#include "benchmark/benchmark.h"

#ifdef ANNLOC_HAVE_MRPT
#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>
#endif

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
#ifdef ANNLOC_HAVE_MRPT
  std::unique_ptr<mrpt::maps::COccupancyGridMap2D> mrpt_grid;
  double mrpt_mean_error = 0, mrpt_median_error = 0, mrpt_p99_error = 0;
  double mrpt_over_cell = 0;  // fraction of beams off by more than one cell
#endif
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

#ifdef ANNLOC_HAVE_MRPT
// MRPT's beam i is at -aperture/2 + i * aperture / (N - 1) from the sensor
// yaw; an aperture of (N - 1) steps and a yaw of -step/2 put it at annloc's
// -pi + i * 2 pi / N.
mrpt::obs::CObservation2DRangeScan MrptScanTemplate(const Scene& s) {
  mrpt::obs::CObservation2DRangeScan scan;
  const double step = 2 * kPi / kBeams;
  scan.aperture = static_cast<float>(step * (kBeams - 1));
  scan.rightToLeft = true;
  scan.maxRange = static_cast<float>(s.laser->options().max_range);
  scan.sensorPose = mrpt::poses::CPose3D(0, 0, 0, -step / 2, 0, 0);
  return scan;
}
#endif

const Scene& GetScene(const std::string& world) {
  static std::map<std::string, std::unique_ptr<Scene>> scenes;
  auto& slot = scenes[world];
  if (slot) return *slot;
  auto s = std::make_unique<Scene>();
  if (world == "csail") {
    // The CSAIL building mapped from its corrected log at 5 cm; the laser
    // as the log's SICK (no return beyond 20 m here).
    const io::CarmenLog log = io::ReadCarmenLog(std::string(ANNLOC_SOURCE_DIR) +
                                                "/data/mit-csail/csail-corrected.log.gz");
    KnownPoseMapperOptions mo;
    mo.max_range = 20.0;
    s->spec.world.grid = BuildKnownPoseMap(io::PosedScansFromCarmen(log, "csail"), mo).grid;
    s->spec.laser.max_range = 20.0;
  } else {
    s->spec = io::LoadWorld(world);
  }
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
#ifdef ANNLOC_HAVE_MRPT
  // The same grid in MRPT (cell value = probability of free: free 1,
  // occupied and unknown 0, as annloc's rays stop at unknown cells too; an
  // unknown cell's 0.5 would let MRPT's rays through) and its error against
  // the exact ranges at the same beam angles.
  const double res = g.resolution();
  s->mrpt_grid = std::make_unique<mrpt::maps::COccupancyGridMap2D>(
      static_cast<float>(lo_c.x()), static_cast<float>(lo_c.x() + g.width() * res),
      static_cast<float>(lo_c.y()), static_cast<float>(lo_c.y() + g.height() * res),
      static_cast<float>(res));
  for (int y = 0; y < g.height(); ++y) {
    for (int x = 0; x < g.width(); ++x) {
      const CellState st = g.state(x, y);
      s->mrpt_grid->setCell(x, y, st == CellState::kFree ? 1.0f : 0.0f);
    }
  }
  std::vector<double> errors;
  mrpt::obs::CObservation2DRangeScan scan = MrptScanTemplate(*s);
  for (size_t k = 0; k < s->poses.size(); k += 4) {
    const Pose2D& p = s->poses[k];
    s->mrpt_grid->laserScanSimulator(scan, mrpt::poses::CPose2D(p.x, p.y, p.theta), 0.6f, kBeams);
    ReferenceScan(*s, p, c.data());
    for (int i = 0; i < kBeams; ++i) {
      errors.push_back(std::abs(static_cast<double>(scan.getScanRange(i)) - c[i]));
    }
  }
  std::sort(errors.begin(), errors.end());
  double sum = 0;
  for (double e : errors) sum += e;
  s->mrpt_mean_error = sum / static_cast<double>(errors.size());
  s->mrpt_p99_error = errors[errors.size() * 99 / 100];
  s->mrpt_median_error = errors[errors.size() / 2];
  s->mrpt_over_cell =
      static_cast<double>(errors.end() - std::upper_bound(errors.begin(), errors.end(), res)) /
      static_cast<double>(errors.size());
#endif
  slot = std::move(s);
  return *slot;
}

// Args: {world index, mode}; mode 1 = accelerated (column walk + free-space
// jumps), 0 = pure (column walk, no jumps), 2 = reference (the textbook
// Amanatides-Woo loop, RayCaster::CastDirTraversal, beam by beam).
const char* const kWorlds[] = {"arena-items", "willow", "csail"};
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
  state.counters["mismatch"] = s.mismatches;
}
BENCHMARK(BM_ScanOneThread)
    ->ArgNames({"world", "fast"})
    ->Args({0, 1})  // arena-items, accelerated
    ->Args({0, 0})  // arena-items, pure traversal
    ->Args({1, 1})  // willow, accelerated
    ->Args({1, 0})  // willow, pure traversal
    ->Args({2, 1})  // csail, accelerated
    ->Args({2, 0})  // csail, pure traversal
    ->Args({0, 2})  // arena-items, reference Amanatides-Woo
    ->Args({1, 2})  // willow, reference Amanatides-Woo
    ->Args({2, 2})  // csail, reference Amanatides-Woo
    ->Unit(benchmark::kMicrosecond);

#ifdef ANNLOC_HAVE_MRPT
// MRPT's laserScanSimulator, one thread, the same poses and beam angles.
void BM_MrptScan(benchmark::State& state) {
  const Scene& s = GetScene(kWorlds[state.range(0)]);
  mrpt::obs::CObservation2DRangeScan scan = MrptScanTemplate(s);
  size_t i = 0;
  for (auto _ : state) {
    const Pose2D& p = s.poses[i++ % s.poses.size()];
    s.mrpt_grid->laserScanSimulator(scan, mrpt::poses::CPose2D(p.x, p.y, p.theta), 0.6f, kBeams);
    benchmark::DoNotOptimize(scan.getScanRange(0));
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::string(kWorlds[state.range(0)]) + " MRPT laserScanSimulator");
  state.counters["rays/s"] =
      benchmark::Counter(kBeams, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["scans/s"] = benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["err_mean_m"] = s.mrpt_mean_error;
  state.counters["err_median_m"] = s.mrpt_median_error;
  state.counters["off>1cell"] = s.mrpt_over_cell;
  state.counters["err_p99_m"] = s.mrpt_p99_error;
}
BENCHMARK(BM_MrptScan)->ArgName("world")->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);
#endif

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
}
BENCHMARK(BM_ScanAllCores)
    ->ArgNames({"world", "fast"})
    ->Args({0, 1})  // arena-items, accelerated
    ->Args({0, 0})  // arena-items, pure traversal
    ->Args({1, 1})  // willow, accelerated
    ->Args({1, 0})  // willow, pure traversal
    ->Args({2, 1})  // csail, accelerated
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
BENCHMARK(BM_BuildCaster)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// Console output as usual, and each benchmark's rays/s kept by name for the
// ratio lines: the "median" aggregate with repetitions (the console may see
// only the aggregates), else the runs themselves.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.error_occurred) continue;
      const auto it = r.counters.find("rays/s");
      if (it == r.counters.end()) continue;
      const std::string name = r.run_name.function_name + "/" + r.run_name.args;
      if (r.run_type == Run::RT_Iteration) {
        rays[name].push_back(it->second);
      } else if (r.aggregate_name == "median") {
        median[name] = it->second;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  // Median rays/s of benchmark 'name', 0 if it did not run.
  double MedianRays(const std::string& name) const {
    if (const auto m = median.find(name); m != median.end()) return m->second;
    if (const auto r = rays.find(name); r != rays.end()) return bench::Median(r->second);
    return 0;
  }
  std::map<std::string, std::vector<double>> rays;
  std::map<std::string, double> median;
};

}  // namespace
}  // namespace annloc

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  annloc::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
#ifdef ANNLOC_HAVE_MRPT
  for (int w = 0; w < 3; ++w) {
    const std::string wi = std::to_string(w);
    const double ra = reporter.MedianRays("BM_ScanOneThread/world:" + wi + "/fast:1");
    const double rm = reporter.MedianRays("BM_MrptScan/world:" + wi);
    if (ra <= 0 || rm <= 0) continue;
    const annloc::Scene& s = annloc::GetScene(annloc::kWorlds[w]);
    std::printf(
        "ratio: annloc/MRPT | ray casting, %s, rays/s per core (annloc exact, mismatches %d; MRPT "
        "error median %.3f m, mean %.3f m, p99 %.3f m, %.1f%% of beams off by > 1 cell) | %.3g | "
        "%.3g | %.1f\n",
        annloc::kWorlds[w], s.mismatches, s.mrpt_median_error, s.mrpt_mean_error, s.mrpt_p99_error,
        100 * s.mrpt_over_cell, ra, rm, ra / rm);
  }
#endif
  return 0;
}
