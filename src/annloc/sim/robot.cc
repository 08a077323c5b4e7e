#include "annloc/sim/robot.h"

#include <algorithm>
#include <cmath>

#include "annloc/common/error.h"

namespace annloc {

Pose2D IntegrateUnicycle(const Pose2D& pose, const VelocityCommand& cmd, double dt) {
  const double dtheta = cmd.omega * dt;
  if (std::abs(dtheta) < 1e-9) {
    // Straight line (second-order term of the arc kept for continuity).
    const double h = pose.theta + 0.5 * dtheta;
    return {pose.x + cmd.v * dt * std::cos(h), pose.y + cmd.v * dt * std::sin(h),
            NormalizeAngle(pose.theta + dtheta)};
  }
  const double r = cmd.v / cmd.omega;
  const double t1 = pose.theta + dtheta;
  return {pose.x + r * (std::sin(t1) - std::sin(pose.theta)),
          pose.y - r * (std::cos(t1) - std::cos(pose.theta)), NormalizeAngle(t1)};
}

OdometryDelta DecomposeMotion(const Pose2D& a, const Pose2D& b, bool reverse) {
  if (!reverse) return OdometryDelta::Between(a, b);
  OdometryDelta d = OdometryDelta::Between({a.x, a.y, a.theta + kPi}, {b.x, b.y, b.theta + kPi});
  d.trans = -d.trans;
  return d;
}

Robot::Robot(const FreeSpace& free_space, RobotOptions options, const Pose2D& start)
    : free_space_(free_space), options_(std::move(options)) {
  options_.Validate();
  Reset(start);
}

bool Robot::PoseIsFree(const Pose2D& pose) const {
  return free_space_.DiscIsFree(pose.translation(), options_.radius);
}

void Robot::Reset(const Pose2D& pose) {
  Require(pose.IsFinite(), "robot: start pose must be finite");
  Require(PoseIsFree(pose), "robot: pose " + pose.DebugString() +
                                " collides with the map (radius " +
                                std::to_string(options_.radius) + " m)");
  true_pose_ = pose;
  odom_pose_ = pose;
  stalled_ = false;
}

bool Robot::Step(const VelocityCommand& cmd, Rng& rng) {
  const double v_max = options_.max_linear_speed, w_max = options_.max_angular_speed;
  command_.v = std::isfinite(cmd.v) ? std::clamp(cmd.v, -v_max, v_max) : 0.0;
  command_.omega = std::isfinite(cmd.omega) ? std::clamp(cmd.omega, -w_max, w_max) : 0.0;
  const double dt = options_.dt;
  const Pose2D target = IntegrateUnicycle(true_pose_, command_, dt);
  // Check the footprint along the arc, no more than a quarter cell apart.
  const double arc = std::abs(command_.v) * dt;
  const double res = free_space_.grid().resolution();
  const int n = std::max(1, static_cast<int>(std::ceil(arc / (0.25 * res))));
  bool collided = false;
  for (int i = 1; i <= n && !collided; ++i) {
    const Pose2D p = i == n ? target : IntegrateUnicycle(true_pose_, command_, dt * i / n);
    collided = !PoseIsFree(p);
  }
  ++steps_;
  stalled_ = collided;
  if (collided) {
    // Stage: a stalled robot does not move; its wheels report no motion.
    ++stall_count_;
    return true;
  }
  const OdometryDelta truth = DecomposeMotion(true_pose_, target, command_.v < 0);
  const OdometryDelta measured = SampleOdometryDelta(truth, options_.odometry_noise, rng);
  odom_pose_ = measured.ApplyTo(odom_pose_);
  distance_ += arc;
  turned_ += std::abs(command_.omega * dt);
  true_pose_ = target;
  return false;
}

}  // namespace annloc
