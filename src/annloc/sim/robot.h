#ifndef ANNLOC_SIM_ROBOT_H_
#define ANNLOC_SIM_ROBOT_H_

#include "annloc/common/random.h"
#include "annloc/geometry/pose2d.h"
#include "annloc/sim/free_space.h"
#include "annloc/sim/robot_options.h"

namespace annloc {

// A velocity command for a differential-drive robot: forward speed v (m/s,
// negative drives backwards) and turn rate omega (rad/s, counter-clockwise).
struct VelocityCommand {
  double v = 0.0;
  double omega = 0.0;
  friend bool operator==(const VelocityCommand&, const VelocityCommand&) = default;
};

// The exact pose after driving 'cmd' for 'dt' seconds from 'pose' on a
// unicycle: a circular arc of radius v / omega (a straight line when omega
// is 0). Siegwart & Nourbakhsh, "Introduction to Autonomous Mobile Robots"
// (2004) section 3.2; Thrun et al. (2005) eq. 5.9.
Pose2D IntegrateUnicycle(const Pose2D& pose, const VelocityCommand& cmd, double dt);

// A simulated differential-drive robot in a static world, stepped at the fixed
// interval RobotOptions::dt as Stage does.
//
// Each Step() clamps the command to the speed limits, integrates the arc
// exactly and checks the footprint disc against the grid (occupied, unknown
// and outside cells block) at points along the arc no more than a quarter
// cell apart. If any of them collides, the robot stays in its pose from
// before the step and the step is reported as stalled (Stage's "stall").
//
// Odometry is what the wheel encoders would report: the true motion of the
// step, decomposed as in Thrun's odometry model (rot1, trans, rot2; backwards
// motion as a negative translation so that reversing is not a half turn),
// corrupted by SampleOdometryDelta with RobotOptions::odometry_noise and
// accumulated on the odometry pose, so dead reckoning drifts as on a real
// robot. The odometry frame starts equal to the true start pose.
class Robot {
 public:
  // 'free_space' must outlive the robot. Throws InputError when the options
  // are invalid or the start pose is not collision-free.
  Robot(const FreeSpace& free_space, RobotOptions options, const Pose2D& start);

  // Advances one step of options().dt with 'cmd', drawing odometry noise from
  // 'rng'. Returns true when the robot collided (stalled) this step.
  bool Step(const VelocityCommand& cmd, Rng& rng);

  const Pose2D& true_pose() const { return true_pose_; }
  const Pose2D& odom_pose() const { return odom_pose_; }
  // The last command after clamping to the speed limits.
  const VelocityCommand& command() const { return command_; }
  bool stalled() const { return stalled_; }
  // Simulated time (s) and number of steps and stalled steps so far.
  double time() const { return steps_ * options_.dt; }
  long steps() const { return steps_; }
  long stall_count() const { return stall_count_; }
  // Total distance driven and angle turned (true motion, m and rad).
  double distance() const { return distance_; }
  double turned() const { return turned_; }
  const RobotOptions& options() const { return options_; }

  // True when the footprint at 'pose' overlaps no blocking cell.
  bool PoseIsFree(const Pose2D& pose) const;
  // Places the robot (true and odometry pose) at 'pose'; throws InputError if
  // the pose collides.
  void Reset(const Pose2D& pose);

 private:
  const FreeSpace& free_space_;
  RobotOptions options_;
  Pose2D true_pose_;
  Pose2D odom_pose_;
  VelocityCommand command_;
  bool stalled_ = false;
  long steps_ = 0;
  long stall_count_ = 0;
  double distance_ = 0.0;
  double turned_ = 0.0;
};

// The odometry decomposition of a motion from 'a' to 'b' for a robot that may
// drive backwards: when 'reverse' is set the translation is negative and rot1
// is measured from the backwards direction (Thrun's decomposition with the
// heading flipped), so reversing does not count as two half turns.
OdometryDelta DecomposeMotion(const Pose2D& a, const Pose2D& b, bool reverse);

}  // namespace annloc

#endif  // ANNLOC_SIM_ROBOT_H_
