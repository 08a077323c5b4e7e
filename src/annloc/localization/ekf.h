#ifndef ANNLOC_LOCALIZATION_EKF_H_
#define ANNLOC_LOCALIZATION_EKF_H_

// Extended Kalman filter over (x, y, theta): prediction with the odometry
// motion model linearised as in Thrun, Burgard & Fox, "Probabilistic
// Robotics" (2005), Table 7.3 (there for the velocity model; here for the
// odometry model of section 5.4, with u = (rot1, trans, rot2)), and
// correction with absolute pose measurements z = (x, y, theta) + noise,
// h(x) = x, H = I, whose covariance R comes with each measurement (e.g. the
// neural network's). Measurements are validated by a Mahalanobis gate on the
// innovation (section 7.5 / Bar-Shalom's chi-square test) and by their
// confidence.

#include <cstdint>
#include <optional>
#include <string>

#include "Eigen/Core"
#include "annloc/localization/localizer.h"
#include "annloc/sim/motion_model.h"

namespace annloc {

// Linearisation of g(x, u) = (x + trans cos(theta + rot1), y + trans
// sin(theta + rot1), theta + rot1 + rot2) at 'pose': G = dg/dx, V = dg/du and
// the motion noise M = diag(alpha1 rot1^2 + alpha2 trans^2, alpha3 trans^2 +
// alpha4 (rot1^2 + rot2^2), alpha1 rot2^2 + alpha2 trans^2) (Table 5.6).
struct OdometryJacobians {
  Eigen::Matrix3d G, V, M;
};
OdometryJacobians LinearizeOdometry(const Pose2D& pose, const OdometryDelta& u,
                                    const OdometryNoise& noise);

// EKF prediction (Table 7.3 lines 2-7 for the odometry model): mean
// g(pose, u), covariance G cov G^T + V M V^T.
void PredictOdometry(const OdometryDelta& u, const OdometryNoise& noise, Pose2D* pose,
                     Eigen::Matrix3d* cov);

struct EkfOptions {
  // Motion noise (book form), as MclOptions::motion.
  OdometryNoise motion{0.02, 0.004, 0.02, 0.004};
  // Measurements with innovation nu^T S^-1 nu above this are rejected
  // (> 0; 11.34 = the 99 % point of chi-square with 3 degrees of freedom;
  // +infinity disables the gate).
  double gate_chi2 = 11.345;
  // Measurements below this confidence are ignored, [0, 1].
  double min_confidence = 0.5;
  // After this many consecutive confident measurements fail the gate, the
  // filter re-initialises on the next one (kidnap recovery; >= 0, 0 never).
  int reinit_after_rejections = 10;
  // confidence = 1 / (1 + var_xy / confidence_stddev_m^2) (m, > 0).
  double confidence_stddev_m = 0.3;

  // Throws InputError naming the bad key ("ekf: 'gate_chi2' ...").
  void Validate() const;
};

struct EkfStats {
  long accepted = 0;
  long rejected_gate = 0;
  long rejected_confidence = 0;
  long reinitialisations = 0;
  // Squared Mahalanobis distance of the last confident measurement.
  double last_mahalanobis2 = 0.0;
};

// Keeps the source pointer (may be null: prediction only); the source must
// outlive the filter. Thread-compatible.
class EkfLocalizer : public Localizer {
 public:
  EkfLocalizer(const LaserOptions& laser, const EkfOptions& options,
               PoseMeasurementSource* source = nullptr);

  std::string name() const override { return "ekf"; }
  void Reset(const Pose2D& initial, const Eigen::Matrix3d& cov) override;
  // No Gaussian is uniform: the filter becomes invalid until the first
  // confident measurement, which initialises it (no gate).
  void ResetGlobal() override;
  // Predicts with the odometry step, then asks the source (if any) for a
  // measurement of this scan and corrects with it.
  PoseEstimate Update(const OdometryPair& odom, const LaserScan& scan) override;
  size_t RuntimeBytes() const override { return sizeof(*this); }

  // The correction alone, with gate and confidence test; true when applied.
  bool Correct(const PoseEstimate& measurement);
  void set_source(PoseMeasurementSource* source) { source_ = source; }

  const EkfStats& stats() const { return stats_; }
  PoseEstimate estimate() const;

 private:
  LaserOptions laser_;
  EkfOptions options_;
  PoseMeasurementSource* source_;
  bool initialized_ = false;
  Pose2D mean_;
  Eigen::Matrix3d cov_ = Eigen::Matrix3d::Identity();
  int consecutive_rejections_ = 0;
  EkfStats stats_;
};

}  // namespace annloc

#endif  // ANNLOC_LOCALIZATION_EKF_H_
