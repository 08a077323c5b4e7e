#ifndef ANNLOC_SIM_SIMULATOR_H_
#define ANNLOC_SIM_SIMULATOR_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "annloc/geometry/pose2d.h"
#include "annloc/sensor/laser.h"
#include "annloc/sensor/ray_caster.h"
#include "annloc/sim/controller.h"
#include "annloc/sim/free_space.h"
#include "annloc/sim/paths.h"
#include "annloc/sim/robot.h"
#include "annloc/sim/world_spec.h"

namespace annloc {

// One simulation step of a run. At 'time' the robot is at 'true_pose' (its
// odometry reads 'odom_pose'), the laser returns 'ranges' from the true pose,
// and the controller sends 'command' (clamped to the robot's limits);
// 'collided' tells whether executing that command for one step stalled the
// robot against an obstacle.
struct RunStep {
  double time = 0.0;
  Pose2D true_pose;
  Pose2D odom_pose;
  VelocityCommand command;
  bool collided = false;
  std::vector<float> ranges;
};

// A simulated run, with what is needed to regenerate it.
struct SimRun {
  std::string world_source;
  std::string path;
  uint64_t seed = 0;
  LaserOptions laser;
  RobotOptions robot;
  std::vector<RunStep> steps;
  // The controller finished before the duration ran out.
  bool completed = false;
  int collisions = 0;
};

struct SimulatorOptions {
  // Laser noise and dropouts (LaserOptions) are simulated when true.
  bool laser_noise = true;
  // Record a scan every this many steps (>= 1); other steps keep an empty
  // 'ranges' (the controller still sees the latest scan).
  int scan_every = 1;
  // The controller steers by the odometry pose instead of the true pose
  // (false by default: the paths then follow the map exactly, as driving
  // with perfect localization; true reproduces a dead-reckoning robot).
  bool steer_by_odometry = false;
  // Stop the run after this many consecutive stalled steps (>= 1), so a
  // controller pushing into a wall does not waste the whole duration.
  int max_consecutive_stalls = 50;

  void Validate() const;
};

// Steps a robot and its laser in a static world under a controller.
// Random draws come from two streams derived from the seed (DeriveSeed(seed,
// 0) for odometry, DeriveSeed(seed, 1) for the laser), so switching laser
// noise off does not change the trajectory. Same seed, same run, byte for
// byte. Keeps references to 'spec': it must outlive the simulator.
class Simulator {
 public:
  explicit Simulator(const WorldSpec& spec, SimulatorOptions options = {});

  // Drives 'controller' from 'start' for 'duration' seconds (> 0) or until
  // it is done, whichever comes first.
  SimRun Drive(Controller& controller, const Pose2D& start, double duration, uint64_t seed) const;
  // The same run, each step handed to 'on_step' as it is made instead of
  // kept: the returned SimRun has no steps (its other fields are Drive's),
  // so memory does not grow with the duration.
  SimRun DriveEach(Controller& controller, const Pose2D& start, double duration, uint64_t seed,
                   const std::function<void(const RunStep&)>& on_step) const;

  const FreeSpace& free_space() const { return free_space_; }
  const RayCaster& caster() const { return caster_; }
  const Laser& laser() const { return laser_; }
  const WorldSpec& spec() const { return spec_; }

 private:
  const WorldSpec& spec_;
  SimulatorOptions options_;
  FreeSpace free_space_;
  RayCaster caster_;
  Laser laser_;
};

// Lays out the named path on the world (PlanPath) and drives it for
// 'duration' seconds with the world's robot and laser.
SimRun Drive(const WorldSpec& spec, const std::string& path_name, double duration, uint64_t seed,
             const PathOptions& path_options = {}, const SimulatorOptions& options = {});
// The same run as Drive, each step handed to 'on_step' as it is made
// (Simulator::DriveEach); the returned SimRun has no steps.
SimRun DriveEach(const WorldSpec& spec, const std::string& path_name, double duration,
                 uint64_t seed, const std::function<void(const RunStep&)>& on_step,
                 const PathOptions& path_options = {}, const SimulatorOptions& options = {});

}  // namespace annloc

#endif  // ANNLOC_SIM_SIMULATOR_H_
