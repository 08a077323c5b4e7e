#include "annloc/sim/motion_model.h"

#include <cmath>

#include "annloc/common/error.h"

namespace annloc {
namespace {

constexpr double kMinTrans = 1e-9;

// Zero-mean normal density with variance 'var'; a point mass for var == 0
// is approximated by a very narrow Gaussian so the product stays finite.
double NormalPdf(double x, double var) {
  var = std::max(var, 1e-12);
  return std::exp(-0.5 * x * x / var) / std::sqrt(2 * kPi * var);
}

}  // namespace

void OdometryNoise::Validate() const {
  const double a[] = {alpha1, alpha2, alpha3, alpha4};
  for (int i = 0; i < 4; ++i) {
    Require(std::isfinite(a[i]) && a[i] >= 0,
            "odometry noise: 'alpha" + std::to_string(i + 1) + "' must be >= 0");
  }
}

OdometryDelta OdometryDelta::Between(const Pose2D& a, const Pose2D& b) {
  OdometryDelta d;
  const double dx = b.x - a.x, dy = b.y - a.y;
  d.trans = std::hypot(dx, dy);
  d.rot1 = d.trans < kMinTrans ? 0.0 : AngleDiff(std::atan2(dy, dx), a.theta);
  d.rot2 = AngleDiff(b.theta - a.theta, d.rot1);
  return d;
}

Pose2D OdometryDelta::ApplyTo(const Pose2D& pose) const {
  const double heading = pose.theta + rot1;
  return {pose.x + trans * std::cos(heading), pose.y + trans * std::sin(heading),
          NormalizeAngle(heading + rot2)};
}

OdometryDelta SampleOdometryDelta(const OdometryDelta& d, const OdometryNoise& n, Rng& rng) {
  const double r1 = d.rot1 * d.rot1, t = d.trans * d.trans, r2 = d.rot2 * d.rot2;
  OdometryDelta out;
  out.rot1 = d.rot1 - Gaussian(rng, 0, std::sqrt(n.alpha1 * r1 + n.alpha2 * t));
  out.trans = d.trans - Gaussian(rng, 0, std::sqrt(n.alpha3 * t + n.alpha4 * (r1 + r2)));
  out.rot2 = d.rot2 - Gaussian(rng, 0, std::sqrt(n.alpha1 * r2 + n.alpha2 * t));
  return out;
}

Pose2D SampleMotionModelOdometry(const Pose2D& odom_prev, const Pose2D& odom_now,
                                 const Pose2D& pose_prev, const OdometryNoise& noise, Rng& rng) {
  const OdometryDelta d = OdometryDelta::Between(odom_prev, odom_now);
  return SampleOdometryDelta(d, noise, rng).ApplyTo(pose_prev);
}

double MotionModelOdometryProbability(const Pose2D& odom_prev, const Pose2D& odom_now,
                                      const Pose2D& pose_prev, const Pose2D& pose_now,
                                      const OdometryNoise& n) {
  const OdometryDelta u = OdometryDelta::Between(odom_prev, odom_now);
  const OdometryDelta h = OdometryDelta::Between(pose_prev, pose_now);
  const double r1 = u.rot1 * u.rot1, t = u.trans * u.trans, r2 = u.rot2 * u.rot2;
  const double p1 = NormalPdf(AngleDiff(u.rot1, h.rot1), n.alpha1 * r1 + n.alpha2 * t);
  const double p2 = NormalPdf(u.trans - h.trans, n.alpha3 * t + n.alpha4 * (r1 + r2));
  const double p3 = NormalPdf(AngleDiff(u.rot2, h.rot2), n.alpha1 * r2 + n.alpha2 * t);
  return p1 * p2 * p3;
}

}  // namespace annloc
