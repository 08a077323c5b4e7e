#ifndef ANNLOC_SIM_WORLD_SPEC_H_
#define ANNLOC_SIM_WORLD_SPEC_H_

#include <string>

#include "annloc/sensor/laser.h"
#include "annloc/sim/robot_options.h"
#include "annloc/world/world.h"

namespace annloc {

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
};

}  // namespace annloc

#endif  // ANNLOC_SIM_WORLD_SPEC_H_
