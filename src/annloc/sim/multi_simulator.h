#ifndef ANNLOC_SIM_MULTI_SIMULATOR_H_
#define ANNLOC_SIM_MULTI_SIMULATOR_H_

// Several robots and people in one world, as Stage simulates them: every
// laser sees the map, the people and the other robots.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "annloc/geometry/pose2d.h"
#include "annloc/sensor/laser.h"
#include "annloc/sensor/ray_caster.h"
#include "annloc/sim/controller.h"
#include "annloc/sim/crowd.h"
#include "annloc/sim/free_space.h"
#include "annloc/sim/robot_options.h"
#include "annloc/sim/simulator.h"
#include "annloc/sim/world_spec.h"

namespace annloc {

// One robot of a multi-robot run: its own body, laser and controller.
struct RobotAgent {
  std::string name = "robot";
  RobotOptions robot;
  LaserOptions laser;
  Pose2D start;
  // Steers the robot; not owned, must outlive Drive().
  Controller* controller = nullptr;
};

// A multi-robot run: one SimRun per robot (as Simulator::Drive records it)
// and the people's positions at every step.
struct MultiRun {
  std::vector<std::string> robot_names;
  std::vector<SimRun> robots;
  std::vector<PersonOptions> people;
  // people_positions[k][j]: person j at time k * dt (m, map frame).
  std::vector<std::vector<Eigen::Vector2d>> people_positions;
  double dt = 0.0;
};

// Steps robots and people in lockstep at the robots' common interval dt.
//
// Sensing: each scan is the map's exact ray cast shortened by the discs of
// the people and of the other robots' footprints (OccludeByDiscs), then noise
// and dropouts. Motion: robots collide with the map as in Simulator; robots
// and people do not block each other's motion (the simulator models what
// the lasers see, as if everyone yields), so no run deadlocks.
//
// Randomness: robot i draws odometry noise from DeriveSeed(seed, 2 i) and laser
// noise from DeriveSeed(seed, 2 i + 1), so robot 0 alone in an empty world
// reproduces Simulator::Drive byte for byte; the people walk on
// DeriveSeed(seed, kCrowdStream), independent of the robots. Scans are cast
// on 'threads' threads; the result does not depend on the thread count.
// A robot whose controller is done, or that stalls
// max_consecutive_stalls steps in a row, stops recording and stays where it
// is (still seen by the others). Keeps a reference to 'spec'.
class MultiSimulator {
 public:
  static constexpr uint64_t kCrowdStream = 1'000'003;

  explicit MultiSimulator(const WorldSpec& spec, SimulatorOptions options = {});

  // Throws InputError naming the robot or person when a start overlaps a
  // wall, two robots or a robot and a person overlap at the start, a robot
  // has no controller or the robots' step intervals differ.
  MultiRun Drive(std::span<const RobotAgent> robots, std::vector<PersonOptions> people,
                 double duration, uint64_t seed, int threads = 1) const;

  const FreeSpace& free_space() const { return free_space_; }
  const RayCaster& caster() const { return caster_; }

 private:
  const WorldSpec& spec_;
  SimulatorOptions options_;
  FreeSpace free_space_;
  RayCaster caster_;
};

}  // namespace annloc

#endif  // ANNLOC_SIM_MULTI_SIMULATOR_H_
