#ifndef ANNLOC_SIM_ROBOT_OPTIONS_H_
#define ANNLOC_SIM_ROBOT_OPTIONS_H_

#include <string>

#include "annloc/sim/motion_model.h"

namespace annloc {

// A differential-drive (unicycle) robot as Stage simulates it.
struct RobotOptions {
  // Body radius (m, > 0): the footprint used for collisions and planning.
  double radius = 0.2;
  // Speed limits: |v| <= max_linear_speed (m/s, > 0), |omega| <=
  // max_angular_speed (rad/s, > 0).
  double max_linear_speed = 0.5;
  double max_angular_speed = 1.5;
  // Simulation step (s, > 0); Stage's default interval is 0.1 s.
  double dt = 0.1;
  // Odometry noise (Thrun section 5.4), applied per step.
  OdometryNoise odometry_noise;

  // Throws InputError naming the bad field.
  void Validate() const;
};

}  // namespace annloc

#endif  // ANNLOC_SIM_ROBOT_OPTIONS_H_
