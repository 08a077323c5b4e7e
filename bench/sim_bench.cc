// Simulation throughput: scan collection (samples/s, 360-beam scans on the
// arena-items world) and simulator steps/s (robot + laser + controller).
//
//   ./build/release/bench/sim_bench
//
// Worlds come from io::LoadWorld; when the built-in worlds cannot be found
// the in-code test arena (10 x 8 m with two items) stands in, and the
// benchmark's label says so.

#include <string>

#include "annloc/io/world_file.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/simulator.h"
#include "annloc/sim/test_worlds.h"
#include "benchmark/benchmark.h"

namespace annloc {
namespace {

WorldSpec LoadOrArena(const std::string& name, std::string* label) {
  try {
    WorldSpec spec = io::LoadWorld(name);
    *label = name;
    return spec;
  } catch (const std::exception&) {
    *label = "test-arena (" + name + " not found)";
    return sim_testing::MakeArena(10.0, 8.0, true, false);
  }
}

void BM_CollectRandom360(benchmark::State& state) {
  std::string label;
  WorldSpec spec = LoadOrArena("arena-items", &label);
  spec.laser = LaserPreset("360");
  CollectionSpec cs;
  cs.pattern = "random";
  cs.random.count = static_cast<int>(state.range(0));
  uint64_t seed = 1;
  for (auto _ : state) {
    const Dataset d = Collect(spec, cs, seed++);
    benchmark::DoNotOptimize(d.samples.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.SetLabel(label + ", samples/s");
}
BENCHMARK(BM_CollectRandom360)->Arg(1000)->Unit(benchmark::kMillisecond);

void BM_CollectGrid360(benchmark::State& state) {
  std::string label;
  WorldSpec spec = LoadOrArena("arena-items", &label);
  spec.laser = LaserPreset("360");
  CollectionSpec cs;
  cs.pattern = "grid";
  cs.grid.spacing = 0.5;
  cs.grid.headings = 8;
  size_t samples = 0;
  for (auto _ : state) {
    const Dataset d = Collect(spec, cs, 1);
    samples += d.size();
    benchmark::DoNotOptimize(d.samples.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(samples));
  state.SetLabel(label + ", samples/s");
}
BENCHMARK(BM_CollectGrid360)->Unit(benchmark::kMillisecond);

void BM_SimulatorSteps(benchmark::State& state, const char* path) {
  std::string label;
  WorldSpec spec = LoadOrArena("arena-items", &label);
  spec.laser = LaserPreset("360");
  const Simulator sim(spec);
  const PathPlan plan = PlanPath(path, sim.free_space(), spec.robot.radius);
  size_t steps = 0;
  uint64_t seed = 1;
  for (auto _ : state) {
    std::unique_ptr<Controller> c = MakePathController(plan);
    const SimRun run = sim.Drive(*c, plan.start, 60.0, seed++);
    steps += run.steps.size();
    benchmark::DoNotOptimize(run.steps.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(steps));
  state.SetLabel(label + ", steps/s (360 beams each)");
}
BENCHMARK_CAPTURE(BM_SimulatorSteps, loop, "loop")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulatorSteps, spiral, "spiral")->Unit(benchmark::kMillisecond);

void BM_PlanLawnmower(benchmark::State& state) {
  std::string label;
  const WorldSpec spec = LoadOrArena("rooms", &label);
  const FreeSpace fs(spec.world.grid);
  for (auto _ : state) {
    const PathPlan plan = PlanPath("lawnmower", fs, spec.robot.radius);
    benchmark::DoNotOptimize(plan.waypoints.data());
  }
  state.SetLabel(label);
}
BENCHMARK(BM_PlanLawnmower)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace annloc

BENCHMARK_MAIN();
