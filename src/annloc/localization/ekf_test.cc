#include "annloc/localization/ekf.h"

#include <cmath>

#include "annloc/common/error.h"
#include "annloc/localization/dead_reckoning.h"
#include "annloc/localization/localization_test_helpers.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

using testing_util::AsymmetricWorld;
using testing_util::NoisyOracle;
using testing_util::PositionError;
using testing_util::SimulateRun;
using testing_util::TestLaser;

Eigen::Vector3d Vec(const Pose2D& p) { return {p.x, p.y, p.theta}; }

TEST(EkfTest, JacobiansMatchNumericalDerivatives) {
  const OdometryNoise n{0.01, 0.002, 0.03, 0.004};
  const Pose2D x{1.0, -2.0, 0.7};
  const OdometryDelta u{0.4, 1.5, -0.2};
  const OdometryJacobians j = LinearizeOdometry(x, u, n);
  const double h = 1e-6;
  for (int c = 0; c < 3; ++c) {
    Eigen::Vector3d dx = Eigen::Vector3d::Zero();
    dx[c] = h;
    const Pose2D xp{x.x + dx[0], x.y + dx[1], x.theta + dx[2]};
    const Pose2D xm{x.x - dx[0], x.y - dx[1], x.theta - dx[2]};
    const Eigen::Vector3d g = (Vec(u.ApplyTo(xp)) - Vec(u.ApplyTo(xm))) / (2 * h);
    EXPECT_TRUE(g.isApprox(j.G.col(c), 1e-6)) << c << "\n" << g << "\n" << j.G.col(c);
    const double d[3] = {c == 0 ? h : 0, c == 1 ? h : 0, c == 2 ? h : 0};
    const OdometryDelta up{u.rot1 + d[0], u.trans + d[1], u.rot2 + d[2]};
    const OdometryDelta um{u.rot1 - d[0], u.trans - d[1], u.rot2 - d[2]};
    const Eigen::Vector3d v = (Vec(up.ApplyTo(x)) - Vec(um.ApplyTo(x))) / (2 * h);
    EXPECT_TRUE(v.isApprox(j.V.col(c), 1e-6)) << c;
  }
  // M is diagonal with Table 5.6's variances.
  EXPECT_NEAR(j.M(0, 0), 0.01 * 0.16 + 0.002 * 2.25, 1e-15);
  EXPECT_NEAR(j.M(1, 1), 0.03 * 2.25 + 0.004 * (0.16 + 0.04), 1e-15);
  EXPECT_NEAR(j.M(2, 2), 0.01 * 0.04 + 0.002 * 2.25, 1e-15);
}

TEST(EkfTest, PredictionCovarianceHandComputed) {
  // From (0, 0, 0) with zero covariance, u = (0, 1, 0): V = [[0 1 0] [1 0 0]
  // [1 0 1]], M = diag(a2, a3, a2), so V M V^T = [[a3 0 0] [0 a2 a2]
  // [0 a2 2 a2]].
  const OdometryNoise n{0.01, 0.004, 0.02, 0.003};
  Pose2D p;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  PredictOdometry({0.0, 1.0, 0.0}, n, &p, &cov);
  EXPECT_NEAR(p.x, 1.0, 1e-15);
  Eigen::Matrix3d want;
  want << 0.02, 0, 0, 0, 0.004, 0.004, 0, 0.004, 0.008;
  EXPECT_TRUE(cov.isApprox(want, 1e-12)) << cov;
  // A second step: G carries the heading uncertainty into y.
  PredictOdometry({0.0, 1.0, 0.0}, n, &p, &cov);
  // G = [[1 0 0] [0 1 1] [0 0 1]]: cov_yy = 0.004 + 2 * 0.004 + 0.008 +
  // 0.004 (new) = 0.024.
  EXPECT_NEAR(cov(1, 1), 0.024, 1e-12);
  EXPECT_NEAR(cov(0, 0), 0.04, 1e-12);
}

TEST(EkfTest, CorrectionHandComputed) {
  // Sigma = I, R = I, z - mu = (1, 0, 0): K = 1/2 I, mu moves half way and
  // Sigma halves (Table 7.3 lines 9-11 with H = I).
  EkfOptions o;
  o.gate_chi2 = 100;
  EkfLocalizer ekf(TestLaser(), o);
  ekf.Reset({0, 0, 0}, Eigen::Matrix3d::Identity());
  PoseEstimate z;
  z.valid = true;
  z.confidence = 1.0;
  z.pose = {1.0, 0.0, 0.0};
  z.covariance = Eigen::Matrix3d::Identity();
  ASSERT_TRUE(ekf.Correct(z));
  EXPECT_NEAR(ekf.estimate().pose.x, 0.5, 1e-12);
  EXPECT_TRUE(ekf.estimate().covariance.isApprox(0.5 * Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_NEAR(ekf.stats().last_mahalanobis2, 0.5, 1e-12);  // 1^2 / 2
}

TEST(EkfTest, ConvergesWithPerfectMeasurementsAndGatesOutliers) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const Pose2D start{1.0, 1.0, kPi / 2};
  const auto run = SimulateRun(grid, lo, start, 300, 31);
  // 5 cm / 2 degree measurements, one in ten garbage (uniform in the map).
  NoisyOracle oracle(grid, 0.05, DegToRad(2), 0.1, 32);
  EkfLocalizer ekf(lo, {}, &oracle);
  // A wrong, uncertain start: 1 m off.
  ekf.Reset({2.0, 1.5, 0.0}, Eigen::Vector3d(1.0, 1.0, 1.0).asDiagonal());
  double late_worst = 0.0;
  PoseEstimate e;
  for (size_t i = 0; i < run.size(); ++i) {
    oracle.set_truth(run[i].truth);
    e = ekf.Update(run[i].odom, run[i].scan);
    if (i >= 20) late_worst = std::max(late_worst, PositionError(e, run[i].truth));
  }
  EXPECT_LT(late_worst, 0.1);
  EXPECT_LT(std::sqrt(e.covariance(0, 0)), 0.05);
  // Garbage lies metres away and fails the 99 % gate; a uniform draw can
  // land within a few sigma of the truth, so a handful may pass.
  EXPECT_GT(oracle.garbage_count(), 15);
  EXPECT_GE(ekf.stats().rejected_gate, oracle.garbage_count() - 3);
  EXPECT_EQ(ekf.stats().reinitialisations, 0);
}

TEST(EkfTest, IgnoresLowConfidenceAndReinitialisesAfterAKidnap) {
  EkfOptions o;
  o.reinit_after_rejections = 3;
  EkfLocalizer ekf(TestLaser(), o);
  ekf.Reset({0, 0, 0}, Eigen::Matrix3d::Identity() * 0.01);
  PoseEstimate z;
  z.valid = true;
  z.covariance = Eigen::Matrix3d::Identity() * 0.01;
  z.pose = {0.05, 0, 0};
  z.confidence = 0.2;
  EXPECT_FALSE(ekf.Correct(z));
  EXPECT_EQ(ekf.stats().rejected_confidence, 1);
  EXPECT_EQ(ekf.estimate().pose.x, 0.0);
  z.confidence = 0.9;
  z.pose = {5.0, 5.0, 1.0};  // far outside the gate
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(ekf.Correct(z));
  EXPECT_EQ(ekf.estimate().pose.x, 0.0);
  EXPECT_TRUE(ekf.Correct(z));  // the fourth: re-initialise on it
  EXPECT_EQ(ekf.estimate().pose.x, 5.0);
  EXPECT_EQ(ekf.stats().reinitialisations, 1);
}

TEST(EkfTest, GlobalStartWaitsForAMeasurement) {
  const LaserOptions lo = TestLaser();
  EkfLocalizer ekf(lo, {});
  ekf.ResetGlobal();
  const LaserScan scan = Laser(lo).MakeScan();
  EXPECT_FALSE(ekf.Update({{0, 0, 0}, {1, 0, 0}}, scan).valid);
  PoseEstimate z;
  z.valid = true;
  z.confidence = 1.0;
  z.pose = {3.0, 2.0, 0.5};
  z.covariance = Eigen::Matrix3d::Identity() * 0.04;
  EXPECT_TRUE(ekf.Correct(z));
  const PoseEstimate e = ekf.Update({{0, 0, 0}, {1, 0, 0}}, scan);
  EXPECT_TRUE(e.valid);
  EXPECT_NEAR(e.pose.x, 3.0 + std::cos(0.5), 1e-12);
}

TEST(DeadReckoningTest, IntegratesOdometryAndGrowsCovariance) {
  const LaserOptions lo = TestLaser();
  const LaserScan scan = Laser(lo).MakeScan();
  DeadReckoning dr(lo, {});
  dr.Reset({1.0, 2.0, kPi / 2}, Eigen::Matrix3d::Zero());
  // Odometry frame rotated and shifted: only the relative motion counts.
  const Pose2D f{5.0, -1.0, 0.3};
  PoseEstimate e = dr.Update({f * Pose2D{0, 0, 0}, f * Pose2D{1.0, 0, 0.2}}, scan);
  EXPECT_NEAR(e.pose.x, 1.0, 1e-12);
  EXPECT_NEAR(e.pose.y, 3.0, 1e-12);
  EXPECT_NEAR(e.pose.theta, kPi / 2 + 0.2, 1e-12);
  const double v1 = e.covariance(0, 0) + e.covariance(1, 1);
  e = dr.Update({{0, 0, 0}, {1.0, 0, 0}}, scan);
  EXPECT_GT(e.covariance(0, 0) + e.covariance(1, 1), v1);
  EXPECT_TRUE(e.valid);
  dr.ResetGlobal();
  e = dr.Update({{0, 0, 0}, {1.0, 0, 0}}, scan);
  EXPECT_FALSE(e.valid);
  EXPECT_EQ(e.confidence, 0.0);
}

}  // namespace
}  // namespace annloc
