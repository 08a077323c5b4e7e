#ifndef ANNLOC_IO_WORLD_FILE_H_
#define ANNLOC_IO_WORLD_FILE_H_

// annloc world files: a map plus items, labelled rooms and the default laser
// and robot of the world.
//
//   WorldSpec spec = io::LoadWorld("arena-items");       // built-in name
//   WorldSpec spec = io::LoadWorld("my/world.yaml");     // world file
//   WorldSpec spec = io::LoadWorld("maps/willow/map.yaml");  // map_server YAML
//
// Format (every key optional unless stated; unknown keys are errors naming
// file, line and key; angles in degrees, lengths in metres):
//
//   name: arena-items
//   description: free text
//   map:                          # required, one of:
//     yaml: arena/map.yaml        #   a map_server YAML (relative to this file)
//     image: arena.pgm            #   or a Stage-like floorplan bitmap
//     size: [10.0, 10.0]          #     scaled to this size (square pixels)
//     origin: [0, 0, 0]           #     lower-left corner [x, y, theta_deg]
//   items:
//     - {name: crate, shape: rectangle, pose: [2, 3, 30], size: [1.0, 0.5]}
//     - {name: drum, shape: circle, pose: [7, 7, 0], radius: 0.3}
//   rooms:
//     - {name: kitchen, polygon: [[0, 0], [4, 0], [4, 3], [0, 3]]}
//     - {name: door-1, polygon: [...], door: true}
//   laser: {preset: "360", fov_deg: 360, beams: 360, min_range: 0.05,
//           max_range: 8, noise: 0.01, dropout: 0, mount: [0, 0, 0]}
//   robot: {radius: 0.2, max_linear_speed: 0.5, max_angular_speed: 1.5,
//           dt: 0.1, odometry_noise: {alpha1: .., alpha2: .., alpha3: ..,
//           alpha4: ..}}
//
// 'noise' is the standard deviation of Gaussian range noise (m); 'dropout'
// the probability that a beam reports max range.
//
// Several robots, people and movable items (for `annloc drive` and the
// multi-robot simulator; WorldSpec::robots and ::people):
//
//   robots:
//     - name: r1                  # required, unique
//       start: [2, 3, 90]         # required, [x, y, theta_deg]
//       laser: {preset: "360"}    # required: each robot has its own laser
//       robot: {radius: 0.2, odometry_noise: {alpha1: 0.1}}  # default: 'robot'
//       path: [[4, 3], [4, 6]]    # waypoints, driven 'laps' times (default 1)
//     - {name: r2, start: [8, 3, 0], laser: {preset: sick}, pattern: spiral}
//   people:                       # discs every laser sees, the map does not
//     - {name: ann, radius: 0.25, speed: 1.2, path: [[1, 1], [5, 1], [5, 4]]}
//     - {name: bob, start: [6, 6], speed: 0.8, turn_stddev: 0.8}  # random walk
//   movables:                     # items moved since the map was made
//     - {name: cart, position: [3, 8], radius: 0.4}
//
// A robot has exactly one of 'path' or 'pattern' (spiral, rotate with
// 'turns', stand); a person exactly one of 'path' (a closed loop) or
// 'start' (a random walk). Errors name the entity and the line: a robot
// without a laser, a body inside a wall or off the map, two robots (or a
// robot and a person) overlapping at the start, a leg of a path that leaves
// the free space of the body's radius.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "annloc/sensor/laser.h"
#include "annloc/sim/world_spec.h"

namespace annloc::io {

// Loads a world: a built-in name (worlds/NAME.yaml, see WorldsDirectory()),
// an annloc world file, or a bare ROS map_server YAML (then the default laser
// and robot). Validates the laser and robot options. Throws InputError.
WorldSpec LoadWorld(const std::string& name_or_path);

// Loads an annloc world file (not a built-in name).
WorldSpec LoadWorldFile(const std::string& path);

// The folder of the built-in worlds: $ANNLOC_WORLDS_DIR if set, else a
// "worlds" folder found from the executable (/proc/self/exe; e.g.
// build/release/apps/annloc -> ../../../worlds), else the source tree's
// (ANNLOC_SOURCE_DIR "/worlds"). Throws InputError if none exists.
std::filesystem::path WorldsDirectory();

// Names of the built-in worlds (the *.yaml files of WorldsDirectory()),
// sorted.
std::vector<std::string> BuiltinWorldNames();

// Command-line overrides of a world's laser. A preset replaces the whole
// laser first (keeping the world's mount); then each given field is set.
struct LaserOverrides {
  std::optional<std::string> preset;
  std::optional<double> fov_deg;
  std::optional<int> beams;
  std::optional<double> min_range;
  std::optional<double> max_range;
  // Gaussian range noise standard deviation (m).
  std::optional<double> noise;
  std::optional<double> dropout;
};

// Returns 'base' with the overrides applied, validated.
LaserOptions ApplyLaserOverrides(const LaserOptions& base, const LaserOverrides& o);

}  // namespace annloc::io

#endif  // ANNLOC_IO_WORLD_FILE_H_
