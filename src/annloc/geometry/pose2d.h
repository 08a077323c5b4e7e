#ifndef ANNLOC_GEOMETRY_POSE2D_H_
#define ANNLOC_GEOMETRY_POSE2D_H_

#include <cmath>
#include <iosfwd>
#include <numbers>
#include <string>

#include "Eigen/Core"

namespace annloc {

inline constexpr double kPi = std::numbers::pi;

// Wraps an angle in radians to [-pi, pi).
inline double NormalizeAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  return a - kPi;
}

// Smallest signed difference a - b in radians, in [-pi, pi).
inline double AngleDiff(double a, double b) { return NormalizeAngle(a - b); }

inline constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }
inline constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }

// A rigid 2-D pose (REP-103: x forward, y left, theta counter-clockwise) in
// metres and radians. As a transform it maps points of its own frame into
// the parent frame: p_parent = R(theta) * p_child + (x, y).
struct Pose2D {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;

  static Pose2D Identity() { return {}; }

  Eigen::Vector2d translation() const { return {x, y}; }

  // Composition: (a * b) is b expressed in a's parent frame.
  Pose2D operator*(const Pose2D& b) const {
    const double c = std::cos(theta), s = std::sin(theta);
    return {x + c * b.x - s * b.y, y + s * b.x + c * b.y, NormalizeAngle(theta + b.theta)};
  }
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const {
    const double c = std::cos(theta), s = std::sin(theta);
    return {x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y()};
  }
  Pose2D inverse() const {
    const double c = std::cos(theta), s = std::sin(theta);
    return {-(c * x + s * y), -(-s * x + c * y), NormalizeAngle(-theta)};
  }

  bool IsFinite() const { return std::isfinite(x) && std::isfinite(y) && std::isfinite(theta); }
  std::string DebugString() const;
};

// The pose of 'b' relative to 'a': a.inverse() * b.
inline Pose2D Between(const Pose2D& a, const Pose2D& b) { return a.inverse() * b; }

// Euclidean distance between the positions of two poses (m).
inline double Distance(const Pose2D& a, const Pose2D& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

std::ostream& operator<<(std::ostream& os, const Pose2D& p);

}  // namespace annloc

#endif  // ANNLOC_GEOMETRY_POSE2D_H_
