#include "annloc/sim/multi_simulator.h"

#include <cmath>
#include <memory>

#include "annloc/common/error.h"
#include "annloc/common/parallel.h"
#include "annloc/sim/robot.h"

namespace annloc {

MultiSimulator::MultiSimulator(const WorldSpec& spec, SimulatorOptions options)
    : spec_(spec), options_(options), free_space_(spec.world.grid), caster_(spec.world.grid) {
  options_.Validate();
  Require(!spec.world.grid.empty(), "simulator: the world has an empty grid");
}

MultiRun MultiSimulator::Drive(std::span<const RobotAgent> agents,
                               std::vector<PersonOptions> people, double duration, uint64_t seed,
                               int threads) const {
  Require(std::isfinite(duration) && duration > 0, "simulator: duration must be > 0 s");
  Require(!agents.empty(), "simulator: no robot to drive");
  const size_t n = agents.size();
  const double dt = agents[0].robot.dt;
  std::vector<Laser> lasers;
  std::vector<Robot> robots;
  lasers.reserve(n);
  robots.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const RobotAgent& a = agents[i];
    const std::string who = "robot '" + a.name + "': ";
    Require(a.controller != nullptr, who + "has no controller");
    Require(a.robot.dt == dt, who + "its step interval differs from robot '" + agents[0].name +
                                  "' (all robots step together)");
    try {
      a.robot.Validate();
      a.laser.Validate();
      robots.emplace_back(free_space_, a.robot, a.start);
    } catch (const InputError& e) {
      throw InputError(who + e.what());
    }
    lasers.emplace_back(a.laser);
    for (size_t j = 0; j < i; ++j) {
      const double gap = (a.start.translation() - agents[j].start.translation()).norm();
      Require(gap > a.robot.radius + agents[j].robot.radius,
              who + "overlaps robot '" + agents[j].name + "' at the start");
    }
  }
  Crowd crowd(free_space_, std::move(people), DeriveSeed(seed, kCrowdStream));
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < crowd.size(); ++j) {
      const double gap = (agents[i].start.translation() - crowd.positions()[j]).norm();
      Require(gap > agents[i].robot.radius + crowd.people()[j].radius,
              "robot '" + agents[i].name + "': overlaps person '" + crowd.people()[j].name +
                  "' at the start");
    }
  }

  std::vector<Rng> motion_rng, laser_rng;
  for (size_t i = 0; i < n; ++i) {
    motion_rng.emplace_back(DeriveSeed(seed, 2 * i));
    laser_rng.emplace_back(DeriveSeed(seed, 2 * i + 1));
  }
  MultiRun out;
  out.dt = dt;
  out.people = crowd.people();
  out.robots.resize(n);
  for (size_t i = 0; i < n; ++i) {
    out.robot_names.push_back(agents[i].name);
    SimRun& run = out.robots[i];
    run.world_source = spec_.source;
    run.path = agents[i].controller->name();
    run.seed = seed;
    run.laser = agents[i].laser;
    run.robot = agents[i].robot;
  }
  std::vector<LaserScan> scans;
  for (size_t i = 0; i < n; ++i) scans.push_back(lasers[i].MakeScan());
  std::vector<int> stalls(n, 0);
  std::vector<char> active(n, 1);
  const long steps = static_cast<long>(std::floor(duration / dt + 1e-9));
  std::vector<Disc> discs;
  for (long k = 0; k <= steps; ++k) {
    // Everything a laser can see this step: people, then every robot's body.
    discs = crowd.Discs();
    const size_t first_robot = discs.size();
    for (size_t i = 0; i < n; ++i) {
      discs.push_back({robots[i].true_pose().translation(), agents[i].robot.radius});
    }
    out.people_positions.push_back(crowd.positions());
    const bool scan_now = k % options_.scan_every == 0;
    if (scan_now) {
      ParallelFor(static_cast<int>(n), threads, [&](int i) {
        if (!active[i]) return;
        // The robot's own body is not an obstacle to its laser.
        std::vector<Disc> others(discs.begin(), discs.end());
        others.erase(others.begin() + static_cast<std::ptrdiff_t>(first_robot + i));
        lasers[i].ScanInto(caster_, robots[i].true_pose(),
                           options_.laser_noise ? &laser_rng[i] : nullptr, scans[i].ranges.data(),
                           others);
      });
    }
    bool any_active = false;
    for (size_t i = 0; i < n; ++i) {
      if (!active[i]) continue;
      SimRun& run = out.robots[i];
      RunStep step;
      step.time = k * dt;
      step.true_pose = robots[i].true_pose();
      step.odom_pose = robots[i].odom_pose();
      if (scan_now) step.ranges = scans[i].ranges;
      Controller& controller = *agents[i].controller;
      if (controller.done() || k == steps) {
        run.completed = controller.done();
        run.steps.push_back(std::move(step));
        active[i] = 0;
        continue;
      }
      ControllerInput in;
      in.time = step.time;
      in.pose = options_.steer_by_odometry ? robots[i].odom_pose() : robots[i].true_pose();
      in.scan = &scans[i];
      in.laser_mount = agents[i].laser.mount;
      step.collided = robots[i].Step(controller.Update(in), motion_rng[i]);
      step.command = robots[i].command();
      run.steps.push_back(std::move(step));
      if (run.steps.back().collided) {
        ++run.collisions;
        if (++stalls[i] >= options_.max_consecutive_stalls) active[i] = 0;
      } else {
        stalls[i] = 0;
      }
      any_active = any_active || active[i];
    }
    if (!any_active) break;
    crowd.Step(dt);
  }
  return out;
}

}  // namespace annloc
