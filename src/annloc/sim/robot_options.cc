#include "annloc/sim/robot_options.h"

#include <cmath>

#include "annloc/common/error.h"

namespace annloc {

void RobotOptions::Validate() const {
  Require(std::isfinite(radius) && radius > 0, "robot: 'radius' must be > 0");
  Require(std::isfinite(max_linear_speed) && max_linear_speed > 0,
          "robot: 'max_linear_speed' must be > 0");
  Require(std::isfinite(max_angular_speed) && max_angular_speed > 0,
          "robot: 'max_angular_speed' must be > 0");
  Require(std::isfinite(dt) && dt > 0 && dt <= 10, "robot: 'dt' must be in (0, 10] s");
  odometry_noise.Validate();
}

}  // namespace annloc
