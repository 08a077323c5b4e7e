#ifndef ANNLOC_SIM_CONTROLLER_H_
#define ANNLOC_SIM_CONTROLLER_H_

#include <string>
#include <vector>

#include "Eigen/Core"
#include "annloc/geometry/pose2d.h"
#include "annloc/sensor/laser.h"
#include "annloc/sim/robot.h"

namespace annloc {

// What a controller sees each step.
struct ControllerInput {
  // Simulated time (s).
  double time = 0.0;
  // The pose the controller steers by (the simulator passes the true pose by
  // default, as a Stage controller with ground-truth localization would;
  // see SimulatorOptions::steer_by_odometry).
  Pose2D pose;
  // The latest scan (may be null), in the laser's own frame.
  const LaserScan* scan = nullptr;
  // The laser's mounting pose on the robot (to interpret 'scan').
  Pose2D laser_mount;
};

// Turns observations into velocity commands, one call per simulation step.
class Controller {
 public:
  virtual ~Controller() = default;
  virtual VelocityCommand Update(const ControllerInput& input) = 0;
  // True once the controller has nothing more to do.
  virtual bool done() const = 0;
  virtual std::string name() const = 0;
};

// A point to drive to, optionally followed by a turn on the spot.
struct Waypoint {
  // Position in the map frame (m).
  Eigen::Vector2d position{0.0, 0.0};
  // Signed angle (rad) to turn in place once the position is reached
  // (positive counter-clockwise; 2*pi*N for N full turns). 0: none.
  double spin = 0.0;
};

struct WaypointFollowerOptions {
  // Cruise speed (m/s, > 0); the robot's own limit still applies.
  double linear_speed = 0.4;
  // Largest turn rate used (rad/s, > 0), also the spin rate.
  double angular_speed = 1.0;
  // Proportional gain from heading error to turn rate (1/s, > 0).
  double heading_gain = 2.0;
  // Above this heading error the robot turns in place (rad, (0, pi]).
  double turn_in_place_threshold = 0.6;
  // A waypoint is reached within this distance (m, > 0).
  double goal_tolerance = 0.05;
  // Speed ramps down linearly inside this distance of a waypoint (m, >= 0),
  // but not below 'min_speed' (m/s, >= 0).
  double slowdown_distance = 0.4;
  double min_speed = 0.05;

  // Throws InputError naming the bad field.
  void Validate() const;
};

// Go-to-goal with proportional heading control (Siegwart & Nourbakhsh 2004,
// section 3.6.2, simplified to heading-only feedback): turns in place while
// the heading error exceeds the threshold, otherwise drives forward with
// v scaled by cos(error) and omega = gain * error. After reaching a
// waypoint it performs the waypoint's spin (integrated from the observed
// heading, so a wrapped angle is counted correctly) and moves on.
class WaypointFollower : public Controller {
 public:
  WaypointFollower(std::vector<Waypoint> waypoints, WaypointFollowerOptions options = {});

  VelocityCommand Update(const ControllerInput& input) override;
  bool done() const override { return next_ >= waypoints_.size(); }
  std::string name() const override { return "waypoints"; }

  // Index of the waypoint being approached (== size() when done).
  size_t next_waypoint() const { return next_; }
  const std::vector<Waypoint>& waypoints() const { return waypoints_; }

 private:
  std::vector<Waypoint> waypoints_;
  WaypointFollowerOptions options_;
  size_t next_ = 0;
  bool spinning_ = false;
  double spin_left_ = 0.0;
  double last_heading_ = 0.0;
};

struct SpiralOptions {
  // Forward speed along the spiral (m/s, > 0).
  double linear_speed = 0.3;
  // Radius of curvature at the start of each spiral (m, > 0).
  double start_radius = 0.3;
  // Growth of the radius per full turn (m, > 0): Archimedean spiral with
  // this spacing between successive rings.
  double spacing = 0.5;
  // The spiral restarts from start_radius beyond this radius (m, > start).
  double max_radius = 6.0;
  // Obstacle check: the arc the robot is about to drive, 'lookahead' (m,
  // > 0) long, must keep every laser return at least robot_radius +
  // side_margin (m, > 0 and >= 0) from the robot's centre; otherwise it
  // avoids.
  double lookahead = 0.5;
  double robot_radius = 0.2;
  double side_margin = 0.1;
  // Turn rate while avoiding (rad/s, > 0); the robot turns in place towards
  // the side whose beams read farther, until the arc of a new spiral is
  // clear over 1.3 * lookahead.
  double avoid_angular_speed = 1.0;
  // Total running time (s, > 0; the controller reports done after it).
  double duration = 1e9;

  void Validate() const;
};

// An expanding spiral that turns away from obstacles: the robot drives at a
// constant speed with curvature 1 / r, r = start_radius + spacing * phi /
// (2 pi) growing with the angle phi turned so far (an Archimedean spiral
// around the start point). When a laser return comes within the robot's
// radius plus a margin of the arc it is about to drive, it turns in place
// towards the more open side until the arc of a fresh spiral is clear, and
// starts that spiral from start_radius there.
// Used by the landmark (room recognition) experiment to wander through the
// rooms.
class SpiralController : public Controller {
 public:
  explicit SpiralController(SpiralOptions options = {});

  VelocityCommand Update(const ControllerInput& input) override;
  bool done() const override { return done_; }
  std::string name() const override { return "spiral"; }

  // Current radius of curvature (m) and whether the robot is avoiding.
  double radius() const { return radius_; }
  bool avoiding() const { return avoiding_; }
  int restarts() const { return restarts_; }

 private:
  // True when the arc of curvature 1 / radius, 'length' m long, passes
  // within the footprint margin of a return of 'in.scan'.
  bool ArcBlocked(const ControllerInput& in, double radius, double length);
  // The mount-frame unit vector of each beam of 'scan', computed once per fan
  // geometry (the same values as evaluating cos and sin per call).
  void CacheBeamDirections(const LaserScan& scan);

  SpiralOptions options_;
  double cached_angle_min_ = 0.0;
  double cached_angle_increment_ = 0.0;
  std::vector<double> beam_cos_, beam_sin_;
  double radius_;
  double phi_ = 0.0;
  bool avoiding_ = false;
  double avoid_sign_ = 1.0;
  bool done_ = false;
  int restarts_ = 0;
  double start_time_ = -1.0;
  double last_heading_ = 0.0;
  bool last_heading_valid_ = false;
};

}  // namespace annloc

#endif  // ANNLOC_SIM_CONTROLLER_H_
