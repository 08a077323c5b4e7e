#include "annloc/localization/ekf.h"

#include <cmath>

#include "Eigen/LU"
#include "annloc/common/error.h"

namespace annloc {

OdometryJacobians LinearizeOdometry(const Pose2D& pose, const OdometryDelta& u,
                                    const OdometryNoise& n) {
  const double h = pose.theta + u.rot1;
  const double c = std::cos(h), s = std::sin(h);
  OdometryJacobians j;
  j.G << 1, 0, -u.trans * s,  //
      0, 1, u.trans * c,      //
      0, 0, 1;
  j.V << -u.trans * s, c, 0,  //
      u.trans * c, s, 0,      //
      1, 0, 1;
  const double r1 = u.rot1 * u.rot1, t = u.trans * u.trans, r2 = u.rot2 * u.rot2;
  j.M = Eigen::Vector3d(n.alpha1 * r1 + n.alpha2 * t, n.alpha3 * t + n.alpha4 * (r1 + r2),
                        n.alpha1 * r2 + n.alpha2 * t)
            .asDiagonal();
  return j;
}

void PredictOdometry(const OdometryDelta& u, const OdometryNoise& noise, Pose2D* pose,
                     Eigen::Matrix3d* cov) {
  const OdometryJacobians j = LinearizeOdometry(*pose, u, noise);
  *pose = u.ApplyTo(*pose);
  *cov = j.G * *cov * j.G.transpose() + j.V * j.M * j.V.transpose();
}

void EkfOptions::Validate() const {
  motion.Validate();
  Require(!std::isnan(gate_chi2) && gate_chi2 > 0, "ekf: 'gate_chi2' must be > 0");
  Require(std::isfinite(min_confidence) && min_confidence >= 0 && min_confidence <= 1,
          "ekf: 'min_confidence' must be in [0, 1]");
  Require(reinit_after_rejections >= 0, "ekf: 'reinit_after_rejections' must be >= 0");
  Require(std::isfinite(confidence_stddev_m) && confidence_stddev_m > 0,
          "ekf: 'confidence_stddev_m' must be > 0");
}

EkfLocalizer::EkfLocalizer(const LaserOptions& laser, const EkfOptions& options,
                           PoseMeasurementSource* source)
    : laser_(laser), options_(options), source_(source) {
  laser_.Validate();
  options_.Validate();
}

void EkfLocalizer::Reset(const Pose2D& initial, const Eigen::Matrix3d& cov) {
  Require(initial.IsFinite(), "ekf: initial pose must be finite");
  CheckCovariance(cov, "ekf: initial covariance");
  mean_ = initial;
  cov_ = cov;
  initialized_ = true;
  consecutive_rejections_ = 0;
}

void EkfLocalizer::ResetGlobal() {
  initialized_ = false;
  consecutive_rejections_ = 0;
}

PoseEstimate EkfLocalizer::estimate() const {
  PoseEstimate e;
  e.pose = mean_;
  e.covariance = cov_;
  e.valid = initialized_;
  e.confidence = initialized_ ? ConfidenceFromCovariance(cov_, options_.confidence_stddev_m) : 0.0;
  return e;
}

bool EkfLocalizer::Correct(const PoseEstimate& z) {
  if (!z.valid || !z.pose.IsFinite() || !z.covariance.allFinite()) return false;
  if (z.confidence < options_.min_confidence) {
    ++stats_.rejected_confidence;
    return false;
  }
  const bool reinit = options_.reinit_after_rejections > 0 &&
                      consecutive_rejections_ >= options_.reinit_after_rejections;
  if (!initialized_ || reinit) {
    mean_ = {z.pose.x, z.pose.y, NormalizeAngle(z.pose.theta)};
    cov_ = z.covariance;
    if (initialized_) ++stats_.reinitialisations;
    initialized_ = true;
    consecutive_rejections_ = 0;
    ++stats_.accepted;
    return true;
  }
  const Eigen::Vector3d nu(z.pose.x - mean_.x, z.pose.y - mean_.y,
                           AngleDiff(z.pose.theta, mean_.theta));
  const Eigen::Matrix3d s = cov_ + z.covariance;
  const Eigen::Matrix3d s_inv = s.inverse();
  const double d2 = nu.dot(s_inv * nu);
  stats_.last_mahalanobis2 = d2;
  if (!(d2 <= options_.gate_chi2)) {
    ++stats_.rejected_gate;
    ++consecutive_rejections_;
    return false;
  }
  consecutive_rejections_ = 0;
  // Table 7.3 lines 8-12 with H = I: K = Sigma S^-1, Joseph form for the
  // covariance so that it stays symmetric positive definite.
  const Eigen::Matrix3d k = cov_ * s_inv;
  const Eigen::Vector3d dx = k * nu;
  mean_ = {mean_.x + dx.x(), mean_.y + dx.y(), NormalizeAngle(mean_.theta + dx.z())};
  const Eigen::Matrix3d i_k = Eigen::Matrix3d::Identity() - k;
  cov_ = i_k * cov_ * i_k.transpose() + k * z.covariance * k.transpose();
  cov_ = 0.5 * (cov_ + cov_.transpose());
  ++stats_.accepted;
  return true;
}

PoseEstimate EkfLocalizer::Update(const OdometryPair& odom, const LaserScan& scan) {
  CheckScan(scan, laser_, name());
  Require(odom.previous.IsFinite() && odom.current.IsFinite(),
          "ekf: odometry poses must be finite");
  if (initialized_) {
    PredictOdometry(OdometryDelta::Between(odom.previous, odom.current), options_.motion, &mean_,
                    &cov_);
  }
  if (source_ != nullptr) {
    const std::optional<PoseEstimate> z = source_->Measure(scan);
    if (z) Correct(*z);
  }
  return estimate();
}

}  // namespace annloc
