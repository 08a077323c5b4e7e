// Simulation throughput: scan collection (samples/s, 360-beam scans on the
// arena-items world) and simulator steps/s (robot + laser + controller).
//
//   ./build/release/bench/sim_bench
//
// Worlds come from io::LoadWorld; when the built-in worlds cannot be found
// the in-code test arena (10 x 8 m with two items) stands in, and the
// benchmark's label says so.

#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "annloc/common/random.h"
#include "annloc/io/world_file.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/multi_simulator.h"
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

// CPU time of the whole process (all threads), s.
double ProcessCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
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

// Stage's use case: robots and people in one world, every laser seeing the
// others. Args: robots, people, threads. Robots drive the reactive spiral
// from random open poses; people random-walk. The counter real_time_factor
// is simulated seconds per wall-clock second (10 Hz lasers, 360 beams),
// cpu_ms_per_sim_s the CPU time of all threads per simulated second.
void BM_MultiRobot(benchmark::State& state) {
  const int n_robots = static_cast<int>(state.range(0));
  const int n_people = static_cast<int>(state.range(1));
  const int threads = static_cast<int>(state.range(2));
  std::string label;
  WorldSpec spec = LoadOrArena("rooms", &label);
  spec.laser = LaserPreset("360");
  const MultiSimulator sim(spec);
  // Random open, mutually apart starts for robots and people (fixed seed).
  Rng rng(17);
  std::vector<Eigen::Vector2d> taken;
  auto place = [&](double clearance) {
    const OccupancyGrid& g = spec.world.grid;
    for (;;) {
      const CellIndex c{static_cast<int>(UniformIndex(rng, g.width())),
                        static_cast<int>(UniformIndex(rng, g.height()))};
      if (sim.free_space().Clearance(c) < clearance) continue;
      const Eigen::Vector2d p = g.CellCenter(c);
      bool apart = true;
      for (const auto& q : taken) apart = apart && (p - q).norm() > 1.0;
      if (!apart) continue;
      taken.push_back(p);
      return p;
    }
  };
  std::vector<Pose2D> starts;
  for (int i = 0; i < n_robots; ++i) {
    const Eigen::Vector2d p = place(spec.robot.radius + 0.3);
    starts.emplace_back(p.x(), p.y(), Uniform(rng, -kPi, kPi));
  }
  std::vector<PersonOptions> people(n_people);
  for (auto& person : people) person.start = place(0.5);
  constexpr double kDuration = 30.0;
  double simulated = 0, cpu = 0;
  uint64_t seed = 1;
  for (auto _ : state) {
    std::vector<std::unique_ptr<Controller>> controllers;
    std::vector<RobotAgent> agents;
    for (int i = 0; i < n_robots; ++i) {
      controllers.push_back(std::make_unique<SpiralController>());
      agents.push_back({"robot" + std::to_string(i), spec.robot, spec.laser, starts[i],
                        controllers.back().get()});
    }
    const double cpu0 = ProcessCpuSeconds();
    const MultiRun run = sim.Drive(agents, people, kDuration, seed++, threads);
    cpu += ProcessCpuSeconds() - cpu0;
    simulated += (run.robots[0].steps.size() - 1) * run.dt;
    benchmark::DoNotOptimize(run.robots.data());
  }
  state.counters["real_time_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  // CPU of all threads per simulated second, which a loaded machine does not
  // inflate as it does wall time; real time on 'threads' idle cores is at
  // least this divided by 'threads'.
  state.counters["cpu_ms_per_sim_s"] = 1e3 * cpu / simulated;
  state.SetLabel(label + ", " + std::to_string(n_robots) + " robots x 360 beams, " +
                 std::to_string(n_people) + " people, " + std::to_string(threads) + " threads");
}
BENCHMARK(BM_MultiRobot)
    ->Args({1, 0, 1})
    ->Args({10, 20, 1})
    ->Args({10, 20, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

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
