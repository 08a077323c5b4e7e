#include "annloc/localization/dead_reckoning.h"

#include <cmath>

#include "annloc/common/error.h"
#include "annloc/localization/ekf.h"

namespace annloc {

void DeadReckoningOptions::Validate() const {
  motion.Validate();
  Require(std::isfinite(confidence_stddev_m) && confidence_stddev_m > 0,
          "dr: 'confidence_stddev_m' must be > 0");
}

DeadReckoning::DeadReckoning(const LaserOptions& laser, const DeadReckoningOptions& options)
    : laser_(laser), options_(options) {
  laser_.Validate();
  options_.Validate();
}

void DeadReckoning::Reset(const Pose2D& initial, const Eigen::Matrix3d& cov) {
  Require(initial.IsFinite(), "dr: initial pose must be finite");
  CheckCovariance(cov, "dr: initial covariance");
  pose_ = initial;
  cov_ = cov;
  known_ = true;
}

void DeadReckoning::ResetGlobal() {
  pose_ = Pose2D::Identity();
  cov_ = Eigen::Matrix3d::Zero();
  known_ = false;
}

PoseEstimate DeadReckoning::Update(const OdometryPair& odom, const LaserScan& scan) {
  CheckScan(scan, laser_, name());
  Require(odom.previous.IsFinite() && odom.current.IsFinite(), "dr: odometry poses must be finite");
  PredictOdometry(OdometryDelta::Between(odom.previous, odom.current), options_.motion, &pose_,
                  &cov_);
  PoseEstimate e;
  e.pose = pose_;
  e.covariance = cov_;
  e.valid = known_;
  e.confidence = known_ ? ConfidenceFromCovariance(cov_, options_.confidence_stddev_m) : 0.0;
  return e;
}

}  // namespace annloc
