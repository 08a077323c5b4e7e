#ifndef ANNLOC_SIM_MOTION_MODEL_H_
#define ANNLOC_SIM_MOTION_MODEL_H_

#include "annloc/common/random.h"
#include "annloc/geometry/pose2d.h"

namespace annloc {

// The odometry motion model of Thrun, Burgard and Fox, "Probabilistic
// Robotics" (2005), section 5.4: a motion between two odometry poses is
// decomposed into a rotation delta_rot1, a translation delta_trans and a
// rotation delta_rot2, each corrupted by zero-mean Gaussian noise whose
// variance is
//   rot1:  alpha1 * rot1^2  + alpha2 * trans^2
//   trans: alpha3 * trans^2 + alpha4 * (rot1^2 + rot2^2)
//   rot2:  alpha1 * rot2^2  + alpha2 * trans^2
// (the book's alphas multiply squared quantities, Table 5.6; AMCL's
// odom_alpha1..4 play the same roles but multiply the unsquared magnitudes
// inside a square root, so values are not interchangeable).
struct OdometryNoise {
  // Rotation noise from rotation (rad^2/rad^2), >= 0.
  double alpha1 = 0.005;
  // Rotation noise from translation (rad^2/m^2), >= 0.
  double alpha2 = 0.001;
  // Translation noise from translation (m^2/m^2), >= 0.
  double alpha3 = 0.005;
  // Translation noise from rotation (m^2/rad^2), >= 0.
  double alpha4 = 0.001;

  static OdometryNoise None() { return {0, 0, 0, 0}; }
  // Throws InputError naming the bad alpha.
  void Validate() const;
};

// The (rot1, trans, rot2) decomposition of the motion from 'a' to 'b'.
// For a pure rotation (trans below 1e-9 m) rot1 is 0 and rot2 carries it all,
// so that the noise of a turn in place does not depend on atan2 of noise.
struct OdometryDelta {
  double rot1 = 0.0;
  double trans = 0.0;
  double rot2 = 0.0;

  static OdometryDelta Between(const Pose2D& a, const Pose2D& b);
  // Applies this motion to 'pose'.
  Pose2D ApplyTo(const Pose2D& pose) const;
};

// Draws a noisy version of 'delta' (Table 5.6, sample_motion_model_odometry).
OdometryDelta SampleOdometryDelta(const OdometryDelta& delta, const OdometryNoise& noise, Rng& rng);

// Samples x_t ~ p(x_t | u_t, x_{t-1}) with u_t the odometry motion from
// 'odom_prev' to 'odom_now' (Table 5.6).
Pose2D SampleMotionModelOdometry(const Pose2D& odom_prev, const Pose2D& odom_now,
                                 const Pose2D& pose_prev, const OdometryNoise& noise, Rng& rng);

// The density p(x_t | u_t, x_{t-1}) (Table 5.5, motion_model_odometry).
double MotionModelOdometryProbability(const Pose2D& odom_prev, const Pose2D& odom_now,
                                      const Pose2D& pose_prev, const Pose2D& pose_now,
                                      const OdometryNoise& noise);

}  // namespace annloc

#endif  // ANNLOC_SIM_MOTION_MODEL_H_
