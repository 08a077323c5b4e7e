#ifndef ANNLOC_LOCALIZATION_LOCALIZER_H_
#define ANNLOC_LOCALIZATION_LOCALIZER_H_

// The common interface of annloc's localizers (dead reckoning, Markov grid,
// Monte Carlo, EKF, hybrid) and the small pieces they share: the pose
// estimate they report, the odometry input, the pose-measurement source (the
// neural network implements it) and weighted pose statistics.
//
// Typical use:
//   std::unique_ptr<Localizer> loc = MakeLocalizer("mcl", grid, laser, opts);
//   loc->ResetGlobal();
//   for (const Step& s : run) {
//     PoseEstimate e = loc->Update({s.odom_prev, s.odom_now}, s.scan);
//     if (e.valid && e.confidence > 0.5) Use(e.pose);
//   }

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "annloc/geometry/pose2d.h"
#include "annloc/sensor/laser.h"

namespace annloc {

// A localizer's belief summarised as a Gaussian.
struct PoseEstimate {
  // Mean pose in the map frame (m, rad).
  Pose2D pose;
  // Covariance of (x, y, theta) (m^2, m*rad, rad^2).
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  // How much to trust 'pose', in [0, 1]. Each localizer documents its
  // definition; 0 means "no idea".
  double confidence = 0.0;
  // False before any Reset*(), or when the localizer has no pose at all
  // (dead reckoning and EKF after ResetGlobal() until they get one).
  bool valid = false;
};

// One odometry step: the robot's odometry pose before and after the motion
// (the odometry frame, m, rad), as AMCL consumes them. Only the relative
// motion Between(previous, current) is used, so the odometry frame may be
// arbitrary; consecutive steps need not share endpoints.
struct OdometryPair {
  Pose2D previous;
  Pose2D current;
};

// Something that measures the absolute pose from one scan: the neural
// network (scan -> x, y, heading) implements this, tests use a noisy oracle.
// A returned estimate must carry its covariance (the measurement noise R of
// the EKF) and a confidence in [0, 1]; nullopt means "no opinion".
class PoseMeasurementSource {
 public:
  virtual ~PoseMeasurementSource() = default;
  virtual std::optional<PoseEstimate> Measure(const LaserScan& scan) = 0;
  // Candidate poses for one scan, the one Measure() returns first, then the
  // alternatives by decreasing confidence (each confidence the source's
  // belief in that candidate, [0, 1]). A source that knows only one answer
  // keeps this default: Measure()'s answer alone (or nothing).
  virtual std::vector<PoseEstimate> Hypotheses(const LaserScan& scan) {
    std::vector<PoseEstimate> h;
    if (std::optional<PoseEstimate> z = Measure(scan)) h.push_back(*z);
    return h;
  }
};

class Localizer {
 public:
  virtual ~Localizer() = default;
  // "dr", "markov", "mcl", "ekf" or "hybrid".
  virtual std::string name() const = 0;

  // Tracking start: the belief becomes N(initial, cov) (cov: x, y, theta).
  virtual void Reset(const Pose2D& initial, const Eigen::Matrix3d& cov) = 0;
  // Unknown start: the belief becomes uniform over the free space.
  virtual void ResetGlobal() = 0;

  // Incorporates one odometry step and the scan taken at its end, and
  // returns the estimate of the pose at the end of the step. Throws
  // InputError when the scan does not match the configured laser.
  virtual PoseEstimate Update(const OdometryPair& odom, const LaserScan& scan) = 0;

  // Bytes of maps, models and state the localizer holds at run time.
  virtual size_t RuntimeBytes() const = 0;
};

// Throws InputError ("<who>: scan has N beams, laser 'beams' is M", ...) when
// 'scan' does not come from a laser with 'laser's geometry.
void CheckScan(const LaserScan& scan, const LaserOptions& laser, const std::string& who);

// Throws InputError naming 'key' unless 'cov' is a finite, symmetric,
// positive semi-definite 3x3 matrix.
void CheckCovariance(const Eigen::Matrix3d& cov, const std::string& key);

// A weighted set of poses reduced to mean and covariance; theta is averaged
// on the circle (atan2 of the weighted mean of sin and cos) and its variance
// is taken of the wrapped differences to that mean (AMCL's
// pf_cluster_stats got this wrong, ros-planning/navigation #869).
struct PoseMoments {
  Pose2D mean;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double total_weight = 0.0;
};
// 'weights' may be unnormalised (>= 0, not all 0); empty 'weights' means all 1.
PoseMoments WeightedPoseMoments(const std::vector<Pose2D>& poses,
                                const std::vector<double>& weights);

// A confidence in [0, 1] from a pose covariance: 1 / (1 + var_xy / s^2)
// with var_xy = cov(0,0) + cov(1,1) and s = 'reference_stddev_m' (the
// position spread at which the confidence is one half).
double ConfidenceFromCovariance(const Eigen::Matrix3d& cov, double reference_stddev_m);

}  // namespace annloc

#endif  // ANNLOC_LOCALIZATION_LOCALIZER_H_
