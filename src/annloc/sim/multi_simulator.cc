#include "annloc/sim/multi_simulator.h"

#include <algorithm>
#include <barrier>
#include <cmath>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

#include "annloc/common/error.h"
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
  for (SimRun& run : out.robots) run.steps.reserve(static_cast<size_t>(steps) + 1);
  out.people_positions.reserve(static_cast<size_t>(steps) + 1);

  // Everything a laser can see this step: the people, then every robot's
  // body; others[i] is that list without robot i's own body (its laser does
  // not see it). Rebuilt in place each step, so stepping allocates nothing.
  std::vector<Disc> discs;
  std::vector<std::vector<Disc>> others(n);
  const size_t first_robot = crowd.size();
  auto snapshot = [&] {
    discs.clear();
    for (size_t j = 0; j < crowd.size(); ++j) {
      discs.push_back({crowd.positions()[j], crowd.people()[j].radius});
    }
    for (size_t i = 0; i < n; ++i) {
      discs.push_back({robots[i].true_pose().translation(), agents[i].robot.radius});
    }
    out.people_positions.push_back(crowd.positions());
  };

  // One robot's step k: scan, record, steer, move. Touches only robot i's
  // state and reads the snapshot, so robots step concurrently.
  auto step_robot = [&](size_t i, long k) {
    if (!active[i]) return;
    SimRun& run = out.robots[i];
    RunStep step;
    step.time = static_cast<double>(k) * dt;
    step.true_pose = robots[i].true_pose();
    step.odom_pose = robots[i].odom_pose();
    if (k % options_.scan_every == 0) {
      std::vector<Disc>& seen = others[i];
      seen.assign(discs.begin(), discs.end());
      seen.erase(seen.begin() + static_cast<std::ptrdiff_t>(first_robot + i));
      lasers[i].ScanInto(caster_, robots[i].true_pose(),
                         options_.laser_noise ? &laser_rng[i] : nullptr, scans[i].ranges.data(),
                         seen);
      step.ranges = scans[i].ranges;
    }
    Controller& controller = *agents[i].controller;
    if (controller.done() || k == steps) {
      run.completed = controller.done();
      run.steps.push_back(std::move(step));
      active[i] = 0;
      return;
    }
    ControllerInput in;
    in.time = step.time;
    in.pose = options_.steer_by_odometry ? robots[i].odom_pose() : robots[i].true_pose();
    in.scan = &scans[i];
    in.laser_mount = agents[i].laser.mount;
    step.collided = robots[i].Step(controller.Update(in), motion_rng[i]);
    step.command = robots[i].command();
    const bool collided = step.collided;
    run.steps.push_back(std::move(step));
    if (collided) {
      ++run.collisions;
      if (++stalls[i] >= options_.max_consecutive_stalls) active[i] = 0;
    } else {
      stalls[i] = 0;
    }
  };

  // Workers live for the whole run (not one thread start per step); worker w
  // steps robots w, w + t, ... and all meet at a barrier whose completion
  // moves the people and takes the next snapshot.
  const int t = static_cast<int>(std::clamp<size_t>(threads < 1 ? 1 : threads, 1, n));
  long k = 0;
  bool finished = false;
  std::exception_ptr error;
  std::mutex error_mu;
  auto between_steps = [&]() noexcept {
    bool any_active = false;
    for (size_t i = 0; i < n; ++i) any_active = any_active || active[i];
    if (!any_active || error || k >= steps) {
      finished = true;
      return;
    }
    try {
      crowd.Step(dt);
      ++k;
      snapshot();
    } catch (...) {
      error = std::current_exception();
      finished = true;
    }
  };
  std::barrier sync(t, between_steps);
  auto worker = [&](int w) {
    while (!finished) {
      for (size_t i = static_cast<size_t>(w); i < n; i += static_cast<size_t>(t)) {
        try {
          step_robot(i, k);
        } catch (...) {
          std::lock_guard<std::mutex> lock(error_mu);
          if (!error) error = std::current_exception();
          active[i] = 0;
        }
      }
      sync.arrive_and_wait();
    }
  };
  snapshot();
  {
    std::vector<std::jthread> pool;
    for (int w = 1; w < t; ++w) pool.emplace_back(worker, w);
    worker(0);
  }
  if (error) std::rethrow_exception(error);
  return out;
}

}  // namespace annloc
