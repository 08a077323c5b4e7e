#include "annloc/sim/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "annloc/common/error.h"

namespace annloc {

void WaypointFollowerOptions::Validate() const {
  Require(std::isfinite(linear_speed) && linear_speed > 0,
          "waypoint follower: 'linear_speed' must be > 0");
  Require(std::isfinite(angular_speed) && angular_speed > 0,
          "waypoint follower: 'angular_speed' must be > 0");
  Require(std::isfinite(heading_gain) && heading_gain > 0,
          "waypoint follower: 'heading_gain' must be > 0");
  Require(turn_in_place_threshold > 0 && turn_in_place_threshold <= kPi,
          "waypoint follower: 'turn_in_place_threshold' must be in (0, pi]");
  Require(std::isfinite(goal_tolerance) && goal_tolerance > 0,
          "waypoint follower: 'goal_tolerance' must be > 0");
  Require(std::isfinite(slowdown_distance) && slowdown_distance >= 0,
          "waypoint follower: 'slowdown_distance' must be >= 0");
  Require(std::isfinite(min_speed) && min_speed >= 0 && min_speed <= linear_speed,
          "waypoint follower: 'min_speed' must be in [0, linear_speed]");
}

WaypointFollower::WaypointFollower(std::vector<Waypoint> waypoints, WaypointFollowerOptions options)
    : waypoints_(std::move(waypoints)), options_(options) {
  options_.Validate();
  for (const Waypoint& w : waypoints_) {
    Require(w.position.allFinite() && std::isfinite(w.spin),
            "waypoint follower: waypoints must be finite");
  }
}

VelocityCommand WaypointFollower::Update(const ControllerInput& in) {
  while (next_ < waypoints_.size()) {
    const Waypoint& w = waypoints_[next_];
    if (spinning_) {
      // Count the turn actually made since the last step.
      const double turned = AngleDiff(in.pose.theta, last_heading_);
      last_heading_ = in.pose.theta;
      spin_left_ -= turned;
      const double sign = w.spin > 0 ? 1.0 : -1.0;
      if (spin_left_ * sign <= 1e-3) {
        spinning_ = false;
        ++next_;
        continue;
      }
      // Slow down for the last part so the spin ends close to its angle.
      const double rate = std::min(options_.angular_speed,
                                   std::max(0.1, options_.heading_gain * std::abs(spin_left_)));
      return {0.0, sign * rate};
    }
    const Eigen::Vector2d to_goal = w.position - in.pose.translation();
    const double dist = to_goal.norm();
    if (dist <= options_.goal_tolerance) {
      if (w.spin != 0.0) {
        spinning_ = true;
        spin_left_ = w.spin;
        last_heading_ = in.pose.theta;
        continue;
      }
      ++next_;
      continue;
    }
    const double error = AngleDiff(std::atan2(to_goal.y(), to_goal.x()), in.pose.theta);
    const double omega =
        std::clamp(options_.heading_gain * error, -options_.angular_speed, options_.angular_speed);
    if (std::abs(error) > options_.turn_in_place_threshold) return {0.0, omega};
    double v = options_.linear_speed;
    if (options_.slowdown_distance > 0 && dist < options_.slowdown_distance) {
      v = std::max(options_.min_speed, v * dist / options_.slowdown_distance);
    }
    return {v * std::max(0.0, std::cos(error)), omega};
  }
  return {};
}

void SpiralOptions::Validate() const {
  Require(std::isfinite(linear_speed) && linear_speed > 0, "spiral: 'linear_speed' must be > 0");
  Require(std::isfinite(start_radius) && start_radius > 0, "spiral: 'start_radius' must be > 0");
  Require(std::isfinite(spacing) && spacing > 0, "spiral: 'spacing' must be > 0");
  Require(std::isfinite(max_radius) && max_radius > start_radius,
          "spiral: 'max_radius' must be > start_radius");
  Require(std::isfinite(lookahead) && lookahead > 0, "spiral: 'lookahead' must be > 0");
  Require(std::isfinite(robot_radius) && robot_radius > 0, "spiral: 'robot_radius' must be > 0");
  Require(std::isfinite(side_margin) && side_margin >= 0, "spiral: 'side_margin' must be >= 0");
  Require(std::isfinite(avoid_angular_speed) && avoid_angular_speed > 0,
          "spiral: 'avoid_angular_speed' must be > 0");
  Require(duration > 0, "spiral: 'duration' must be > 0");
}

SpiralController::SpiralController(SpiralOptions options)
    : options_(options), radius_(options.start_radius) {
  options_.Validate();
}

void SpiralController::CacheBeamDirections(const LaserScan& scan) {
  if (beam_cos_.size() == scan.size() && cached_angle_min_ == scan.angle_min &&
      cached_angle_increment_ == scan.angle_increment) {
    return;
  }
  cached_angle_min_ = scan.angle_min;
  cached_angle_increment_ = scan.angle_increment;
  beam_cos_.resize(scan.size());
  beam_sin_.resize(scan.size());
  for (size_t i = 0; i < scan.size(); ++i) {
    beam_cos_[i] = std::cos(scan.BeamAngle(i));
    beam_sin_[i] = std::sin(scan.BeamAngle(i));
  }
}

bool SpiralController::ArcBlocked(const ControllerInput& in, double radius, double length) {
  if (in.scan == nullptr) return false;
  const LaserScan& scan = *in.scan;
  CacheBeamDirections(scan);
  const double keep = options_.robot_radius + options_.side_margin;
  constexpr int kSamples = 8;
  Eigen::Vector2d arc[kSamples + 1];
  for (int k = 0; k <= kSamples; ++k) {
    const double s = length * k / kSamples;
    const Pose2D p = IntegrateUnicycle({}, {1.0, 1.0 / radius}, s);
    arc[k] = p.translation();
  }
  for (size_t i = 0; i < scan.size(); ++i) {
    const double r = scan.ranges[i];
    if (!(r < scan.max_range) || r > length + keep + 1.0) continue;
    const Eigen::Vector2d q = in.laser_mount * Eigen::Vector2d(r * beam_cos_[i], r * beam_sin_[i]);
    for (const Eigen::Vector2d& a : arc) {
      if ((q - a).squaredNorm() < keep * keep) return true;
    }
  }
  return false;
}

VelocityCommand SpiralController::Update(const ControllerInput& in) {
  if (start_time_ < 0) start_time_ = in.time;
  if (in.time - start_time_ >= options_.duration) done_ = true;
  if (done_) return {};
  if (!avoiding_ && ArcBlocked(in, radius_, options_.lookahead)) {
    avoiding_ = true;
    // Turn towards the side whose beams read farther.
    double left = 0.0, right = 0.0;
    for (size_t i = 0; i < in.scan->size(); ++i) {
      const double a = AngleDiff(in.scan->BeamAngle(i) + in.laser_mount.theta, 0.0);
      const double r = std::min<double>(in.scan->ranges[i], in.scan->max_range);
      if (a > 0 && a < kPi / 2 + 0.3) left += r;
      if (a < 0 && a > -kPi / 2 - 0.3) right += r;
    }
    avoid_sign_ = left >= right ? 1.0 : -1.0;
  }
  if (avoiding_) {
    if (!ArcBlocked(in, options_.start_radius, 1.3 * options_.lookahead)) {
      avoiding_ = false;
      radius_ = options_.start_radius;
      phi_ = 0.0;
      ++restarts_;
    } else {
      last_heading_valid_ = false;
      return {0.0, avoid_sign_ * options_.avoid_angular_speed};
    }
  }
  // Archimedean spiral: the radius of curvature grows with the angle turned,
  // taken from the change of the observed heading since the last call.
  if (last_heading_valid_) phi_ += std::abs(AngleDiff(in.pose.theta, last_heading_));
  last_heading_ = in.pose.theta;
  last_heading_valid_ = true;
  radius_ = options_.start_radius + options_.spacing * phi_ / (2 * kPi);
  if (radius_ > options_.max_radius) {
    phi_ = 0.0;
    radius_ = options_.start_radius;
    ++restarts_;
  }
  return {options_.linear_speed, options_.linear_speed / radius_};
}

}  // namespace annloc
