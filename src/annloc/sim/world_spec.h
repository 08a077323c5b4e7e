#ifndef ANNLOC_SIM_WORLD_SPEC_H_
#define ANNLOC_SIM_WORLD_SPEC_H_

#include <string>
#include <vector>

#include "Eigen/Core"
#include "annloc/geometry/pose2d.h"
#include "annloc/sensor/laser.h"
#include "annloc/sim/crowd.h"
#include "annloc/sim/robot_options.h"
#include "annloc/world/world.h"

namespace annloc {

// One declared robot: its own body and odometry noise, its own laser, its
// start and what it does. With a 'path' it follows the waypoints from the
// start 'laps' times (WaypointFollower); without, it runs 'pattern':
//   spiral  the reactive expanding spiral that turns away from what its
//           laser sees (SpiralController), from the start;
//   rotate  'turns' full turns in place at the start;
//   stand   stays at the start (a parked robot the others see).
struct SceneRobot {
  std::string name = "robot";
  RobotOptions robot;
  LaserOptions laser;
  Pose2D start;
  // Map points (m) to drive through, in order; empty: 'pattern'.
  std::vector<Eigen::Vector2d> path;
  // Times the path is driven, [1, 10000] (a lap ends where it began only if
  // the path does).
  int laps = 1;
  std::string pattern = "spiral";
  // rotate: full turns in place, [1, 10000].
  int turns = 2;

  // Throws InputError naming the robot and the bad field.
  void Validate() const;
};

// Everything a simulation needs about a world: the world itself plus the
// default laser and robot that come with it (overridable by the user).
// Loaded by io/world_file.h from a built-in name, an annloc world file or a
// bare ROS map_server YAML.
struct WorldSpec {
  World world;
  LaserOptions laser;
  RobotOptions robot;
  // Where it came from (built-in name or path), for metadata and reports.
  std::string source;
  // The robots and people the world file declares (empty for most worlds:
  // then one robot with 'laser' and 'robot' drives a named path). Movable
  // items are people that stand still (speed 0).
  std::vector<SceneRobot> robots;
  std::vector<PersonOptions> people;
};

}  // namespace annloc

#endif  // ANNLOC_SIM_WORLD_SPEC_H_
