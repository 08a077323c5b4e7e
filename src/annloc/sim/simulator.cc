#include "annloc/sim/simulator.h"

#include <cmath>
#include <utility>

#include "annloc/common/error.h"

namespace annloc {

void SimulatorOptions::Validate() const {
  Require(scan_every >= 1, "simulator: 'scan_every' must be >= 1");
  Require(max_consecutive_stalls >= 1, "simulator: 'max_consecutive_stalls' must be >= 1");
}

Simulator::Simulator(const WorldSpec& spec, SimulatorOptions options)
    : spec_(spec),
      options_(options),
      free_space_(spec.world.grid),
      caster_(spec.world.grid),
      laser_(spec.laser) {
  options_.Validate();
  spec_.robot.Validate();
  Require(!spec.world.grid.empty(), "simulator: the world has an empty grid");
}

SimRun Simulator::Drive(Controller& controller, const Pose2D& start, double duration,
                        uint64_t seed) const {
  Require(std::isfinite(duration) && duration > 0, "simulator: duration must be > 0 s");
  std::vector<RunStep> steps;
  steps.reserve(static_cast<size_t>(std::floor(duration / spec_.robot.dt + 1e-9)) + 1);
  SimRun run = DriveEach(controller, start, duration, seed,
                         [&steps](const RunStep& step) { steps.push_back(step); });
  run.steps = std::move(steps);
  return run;
}

SimRun Simulator::DriveEach(Controller& controller, const Pose2D& start, double duration,
                            uint64_t seed,
                            const std::function<void(const RunStep&)>& on_step) const {
  Require(std::isfinite(duration) && duration > 0, "simulator: duration must be > 0 s");
  Rng motion_rng(DeriveSeed(seed, 0));
  Rng laser_rng(DeriveSeed(seed, 1));
  Robot robot(free_space_, spec_.robot, start);
  SimRun run;
  run.world_source = spec_.source;
  run.path = controller.name();
  run.seed = seed;
  run.laser = spec_.laser;
  run.robot = spec_.robot;
  const double dt = spec_.robot.dt;
  const long steps = static_cast<long>(std::floor(duration / dt + 1e-9));
  LaserScan scan = laser_.MakeScan();
  int stalls_in_a_row = 0;
  for (long k = 0; k <= steps; ++k) {
    RunStep step;
    step.time = k * dt;
    step.true_pose = robot.true_pose();
    step.odom_pose = robot.odom_pose();
    if (k % options_.scan_every == 0) {
      laser_.ScanInto(caster_, robot.true_pose(), options_.laser_noise ? &laser_rng : nullptr,
                      scan.ranges.data());
      step.ranges = scan.ranges;
    }
    if (controller.done() || k == steps) {
      run.completed = controller.done();
      on_step(step);
      break;
    }
    ControllerInput in;
    in.time = step.time;
    in.pose = options_.steer_by_odometry ? robot.odom_pose() : robot.true_pose();
    in.scan = &scan;
    in.laser_mount = spec_.laser.mount;
    const VelocityCommand cmd = controller.Update(in);
    step.collided = robot.Step(cmd, motion_rng);
    step.command = robot.command();
    on_step(step);
    if (step.collided) {
      ++run.collisions;
      if (++stalls_in_a_row >= options_.max_consecutive_stalls) break;
    } else {
      stalls_in_a_row = 0;
    }
  }
  return run;
}

SimRun Drive(const WorldSpec& spec, const std::string& path_name, double duration, uint64_t seed,
             const PathOptions& path_options, const SimulatorOptions& options) {
  const Simulator sim(spec, options);
  const PathPlan plan = PlanPath(path_name, sim.free_space(), spec.robot.radius, path_options);
  std::unique_ptr<Controller> controller = MakePathController(plan, path_options);
  SimRun run = sim.Drive(*controller, plan.start, duration, seed);
  run.path = path_name;
  return run;
}

SimRun DriveEach(const WorldSpec& spec, const std::string& path_name, double duration,
                 uint64_t seed, const std::function<void(const RunStep&)>& on_step,
                 const PathOptions& path_options, const SimulatorOptions& options) {
  const Simulator sim(spec, options);
  const PathPlan plan = PlanPath(path_name, sim.free_space(), spec.robot.radius, path_options);
  std::unique_ptr<Controller> controller = MakePathController(plan, path_options);
  SimRun run = sim.DriveEach(*controller, plan.start, duration, seed, on_step);
  run.path = path_name;
  return run;
}

}  // namespace annloc
