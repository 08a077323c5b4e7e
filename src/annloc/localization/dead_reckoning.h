#ifndef ANNLOC_LOCALIZATION_DEAD_RECKONING_H_
#define ANNLOC_LOCALIZATION_DEAD_RECKONING_H_

// Dead reckoning: the pose is the start pose composed with the odometry
// (thesis section 1.3.2; Thrun section 5.4), and its covariance grows by the
// odometry motion model's linearised noise (the EKF prediction without any
// correction). Scans are checked and otherwise ignored.

#include <string>

#include "annloc/localization/localizer.h"
#include "annloc/sim/motion_model.h"

namespace annloc {

struct DeadReckoningOptions {
  // Motion noise used for the covariance (book form; as MclOptions::motion).
  OdometryNoise motion{0.02, 0.004, 0.02, 0.004};
  // confidence = 1 / (1 + var_xy / confidence_stddev_m^2) (m, > 0).
  double confidence_stddev_m = 0.3;
  // Throws InputError naming the bad key.
  void Validate() const;
};

class DeadReckoning : public Localizer {
 public:
  DeadReckoning(const LaserOptions& laser, const DeadReckoningOptions& options);

  std::string name() const override { return "dr"; }
  void Reset(const Pose2D& initial, const Eigen::Matrix3d& cov) override;
  // Integrates from the map origin but reports valid = false, confidence 0:
  // odometry alone cannot localize globally.
  void ResetGlobal() override;
  PoseEstimate Update(const OdometryPair& odom, const LaserScan& scan) override;
  size_t RuntimeBytes() const override { return sizeof(*this); }

 private:
  LaserOptions laser_;
  DeadReckoningOptions options_;
  bool known_ = false;
  Pose2D pose_;
  Eigen::Matrix3d cov_ = Eigen::Matrix3d::Zero();
};

}  // namespace annloc

#endif  // ANNLOC_LOCALIZATION_DEAD_RECKONING_H_
