#include "annloc/localization/localizer.h"

#include <cmath>

#include "Eigen/Eigenvalues"
#include "annloc/common/error.h"

namespace annloc {

void CheckScan(const LaserScan& scan, const LaserOptions& laser, const std::string& who) {
  Require(static_cast<int>(scan.ranges.size()) == laser.beams,
          who + ": scan has " + std::to_string(scan.ranges.size()) + " beams, laser 'beams' is " +
              std::to_string(laser.beams));
  Require(std::abs(scan.angle_min - laser.angle_min()) < 1e-6,
          who + ": scan 'angle_min' differs from the laser's");
  Require(std::abs(scan.angle_increment - laser.angle_increment()) < 1e-6,
          who + ": scan 'angle_increment' differs from the laser's");
  Require(std::abs(scan.max_range - laser.max_range) < 1e-6,
          who + ": scan 'max_range' differs from the laser's");
}

void CheckCovariance(const Eigen::Matrix3d& cov, const std::string& key) {
  Require(cov.allFinite(), key + ": covariance must be finite");
  Require((cov - cov.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * (1.0 + cov.cwiseAbs().maxCoeff()),
          key + ": covariance must be symmetric");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Require(eig.eigenvalues().minCoeff() >= -1e-12,
          key + ": covariance must be positive semi-definite");
}

PoseMoments WeightedPoseMoments(const std::vector<Pose2D>& poses,
                                const std::vector<double>& weights) {
  Require(weights.empty() || weights.size() == poses.size(),
          "pose moments: 'weights' and 'poses' differ in size");
  PoseMoments m;
  double sx = 0, sy = 0, sc = 0, ss = 0, sw = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    sw += w;
    sx += w * poses[i].x;
    sy += w * poses[i].y;
    sc += w * std::cos(poses[i].theta);
    ss += w * std::sin(poses[i].theta);
  }
  Require(sw > 0, "pose moments: total weight must be > 0");
  m.total_weight = sw;
  m.mean = {sx / sw, sy / sw, std::atan2(ss, sc)};
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < poses.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const Eigen::Vector3d d(poses[i].x - m.mean.x, poses[i].y - m.mean.y,
                            AngleDiff(poses[i].theta, m.mean.theta));
    c += w * d * d.transpose();
  }
  m.covariance = c / sw;
  return m;
}

double ConfidenceFromCovariance(const Eigen::Matrix3d& cov, double reference_stddev_m) {
  const double var = std::max(0.0, cov(0, 0) + cov(1, 1));
  if (!std::isfinite(var)) return 0.0;
  return 1.0 / (1.0 + var / (reference_stddev_m * reference_stddev_m));
}

}  // namespace annloc
