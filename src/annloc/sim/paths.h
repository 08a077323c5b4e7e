#ifndef ANNLOC_SIM_PATHS_H_
#define ANNLOC_SIM_PATHS_H_

#include <memory>
#include <string>
#include <vector>

#include "annloc/geometry/pose2d.h"
#include "annloc/sim/controller.h"
#include "annloc/sim/free_space.h"

namespace annloc {

struct PathOptions {
  // Clearance kept from walls beyond the robot radius (m, >= 0): waypoints
  // and the straight segments between them stay in cells whose clearance
  // is at least radius + margin.
  double margin = 0.15;
  // rotate: full turns in place (>= 1).
  int turns = 2;
  // line: stops along the line, each with one full turn in place (>= 2),
  // and back-and-forth passes (>= 1).
  int line_stops = 5;
  int line_passes = 1;
  // loop: laps of the circuit (>= 1).
  int loop_laps = 1;
  // lawnmower: distance between lanes (m, > 0).
  double lawnmower_spacing = 1.0;
  // How the waypoints are followed and how the spiral is driven.
  WaypointFollowerOptions follower;
  SpiralOptions spiral;

  // Throws InputError naming the bad field.
  void Validate() const;
};

// A named path laid out over a world's free space.
struct PathPlan {
  std::string name;
  // Where the robot starts (collision-free for the radius given).
  Pose2D start;
  // The waypoints to follow (empty for the spiral, which is reactive).
  std::vector<Waypoint> waypoints;
  bool spiral = false;
  // The robot radius the plan was laid out for (m); the spiral controller
  // keeps its returns this far plus its side margin.
  double robot_radius = 0.2;
};

// Names accepted by PlanPath: rotate, line, loop, lawnmower, spiral.
std::vector<std::string> PathNames();

// The most open point of the largest connected free component (the cell of
// largest clearance; ties: first in row-major order), heading 0. Throws
// InputError when no cell has 'clearance' (m).
Pose2D OpenStartPose(const FreeSpace& free_space, double clearance);

// Lays out the named path automatically for any map, built-in or bare:
// the free space is eroded by robot_radius + margin and the path is placed
// inside the largest free component.
//   rotate     turns in place 'turns' times at the start (the most open point).
//   line       back and forth along the map x axis through the start, over
//              the free run of that row, with a full turn at each of
//              'line_stops' stops (the thesis' 1-D + rotation collection).
//   loop       a closed circuit through the component's four extreme points
//              (nearest to the corners of its bounding box), counter-clockwise.
//   lawnmower  boustrophedon lanes 'lawnmower_spacing' apart along map rows.
//   spiral     an expanding spiral from the start that turns away from
//              obstacles (SpiralController).
// Consecutive waypoints are joined by collision-free straight segments
// (FreeSpace::SegmentIsClear); where the direct segment is blocked a
// breadth-first grid path, shortcut by line of sight, is inserted.
// Throws InputError for an unknown name or a map without room for the robot.
PathPlan PlanPath(const std::string& name, const FreeSpace& free_space, double robot_radius,
                  const PathOptions& options = {});

// The controller that drives 'plan'.
std::unique_ptr<Controller> MakePathController(const PathPlan& plan,
                                               const PathOptions& options = {});

}  // namespace annloc

#endif  // ANNLOC_SIM_PATHS_H_
