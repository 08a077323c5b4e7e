#include "annloc/localization/markov.h"

#include <cmath>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/localization/localization_test_helpers.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

using ::testing::HasSubstr;
using testing_util::AsymmetricWorld;
using testing_util::HeadingError;
using testing_util::PositionError;
using testing_util::SimulateRun;
using testing_util::TestLaser;

// Mean position of the belief (m, map frame) and its total mass.
Eigen::Vector3d BeliefMoments(const MarkovLocalizer& m) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (int k = 0; k < m.ntheta(); ++k) {
    for (int j = 0; j < m.ny(); ++j) {
      for (int i = 0; i < m.nx(); ++i) {
        const double p = m.Probability(i, j, k);
        const Pose2D c = m.CellPose(i, j, k);
        s += Eigen::Vector3d(p * c.x, p * c.y, p);
      }
    }
  }
  return s;
}

std::vector<double> HeadingMarginal(const MarkovLocalizer& m) {
  std::vector<double> h(m.ntheta(), 0.0);
  for (int k = 0; k < m.ntheta(); ++k)
    for (int j = 0; j < m.ny(); ++j)
      for (int i = 0; i < m.nx(); ++i) h[k] += m.Probability(i, j, k);
  return h;
}

TEST(MarkovTest, GeometryAndUniformStart) {
  const OccupancyGrid grid = AsymmetricWorld();
  MarkovLocalizer m(grid, TestLaser(), {});
  EXPECT_EQ(m.nx(), 40);
  EXPECT_EQ(m.ny(), 30);
  EXPECT_EQ(m.ntheta(), 72);
  m.ResetGlobal();
  EXPECT_NEAR(BeliefMoments(m).z(), 1.0, 1e-4);
  // Uniform over free cells: an occupied cell has 0, free cells all alike.
  EXPECT_EQ(m.Probability(10, 22, 0), 0.0);  // (2.1, 4.5): inside the 1.6 m box
  EXPECT_FLOAT_EQ(m.Probability(5, 5, 3), m.Probability(30, 20, 60));
  EXPECT_GT(m.RuntimeBytes(), 3 * 40 * 30 * 72 * sizeof(float));
}

TEST(MarkovTest, NoiselessPredictionShiftsTheMeanExactly) {
  // With no motion noise the prediction is a pure bilinear shift, which
  // preserves mass and moves the mean by exactly trans * (cos, sin) of the
  // slice's heading + rot1 (Table 8.1 line 3 with a deterministic motion).
  const OccupancyGrid grid = AsymmetricWorld();
  MarkovOptions o;
  o.motion = OdometryNoise::None();
  MarkovLocalizer m(grid, TestLaser(), o);
  const int k = 36;  // heading -180 + 36.5 * 5 = 2.5 degrees
  const Pose2D c = m.CellPose(12, 15, k);
  m.Reset(c, Eigen::Matrix3d::Zero());  // spreads over ~one cell
  const Eigen::Vector3d before = BeliefMoments(m);
  const std::vector<double> h0 = HeadingMarginal(m);
  const OdometryDelta u{0.3, 0.5, -0.3};
  m.Predict(u);
  const Eigen::Vector3d after = BeliefMoments(m);
  EXPECT_NEAR(after.z(), 1.0, 1e-4);
  const double heading = c.theta + 0.3;
  // The belief spans a few heading bins around k; the mean shift is the
  // average of their shifts: within 0.5 % of the central one.
  EXPECT_NEAR(after.x() - before.x(), 0.5 * std::cos(heading), 0.005);
  EXPECT_NEAR(after.y() - before.y(), 0.5 * std::sin(heading), 0.005);
  // rot1 + rot2 = 0: the heading marginal is unchanged.
  const std::vector<double> h1 = HeadingMarginal(m);
  for (int q = 0; q < m.ntheta(); ++q) EXPECT_NEAR(h1[q], h0[q], 1e-5) << q;
}

TEST(MarkovTest, PredictionBlurMatchesTheMotionModelVariance) {
  // From a single-cell belief, a straight 1 m move with alpha3 = 0.04 gives
  // along-track variance 0.04 m^2: sigma = 0.2 m = 1 cell of blur; the
  // belief's x variance grows by that plus the bilinear split.
  const OccupancyGrid grid = AsymmetricWorld();
  MarkovOptions o;
  o.motion = {0.0, 0.0, 0.04, 0.0};
  o.angle_bins = 72;
  MarkovLocalizer m(grid, TestLaser(), o);
  // Heading bin 36 points along +x (2.5 degrees); start at x = 1.3 m.
  const Pose2D c = m.CellPose(6, 15, 36);
  m.Reset(c, Eigen::Vector3d(1e-6, 1e-6, 1e-6).asDiagonal());
  Eigen::Vector3d mean0 = BeliefMoments(m);
  m.Predict({0.0, 1.0, 0.0});
  const Eigen::Vector3d mean1 = BeliefMoments(m);
  double var_x = 0.0;
  for (int k = 0; k < m.ntheta(); ++k)
    for (int j = 0; j < m.ny(); ++j)
      for (int i = 0; i < m.nx(); ++i) {
        const double dx = m.CellPose(i, j, k).x - mean1.x();
        var_x += m.Probability(i, j, k) * dx * dx;
      }
  EXPECT_NEAR(mean1.x() - mean0.x(), std::cos(DegToRad(2.5)), 0.01);
  // Start variance res^2/12 (Reset's discretisation term, ~0.0033) is
  // mostly lost in the single-cell start; the blur adds 0.04; the split of
  // a 0.999 cell shift adds < 0.001.
  EXPECT_NEAR(var_x, 0.04, 0.006);
}

TEST(MarkovTest, LocalizesGloballyOnASmallAsymmetricWorld) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const auto run = SimulateRun(grid, lo, {1.0, 1.0, kPi / 2}, 120, 21);
  MarkovLocalizer m(grid, lo, {});
  m.ResetGlobal();
  PoseEstimate e;
  for (const auto& s : run) e = m.Update(s.odom, s.scan);
  // The histogram's resolution is 0.2 m / 5 degrees.
  EXPECT_LT(PositionError(e, run.back().truth), 0.2);
  EXPECT_LT(HeadingError(e, run.back().truth), DegToRad(6));
  EXPECT_GT(e.confidence, 0.9);
}

TEST(MarkovTest, TracksFromAKnownStart) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const Pose2D start{1.0, 1.0, kPi / 2};
  const auto run = SimulateRun(grid, lo, start, 200, 22);
  MarkovLocalizer m(grid, lo, {});
  m.Reset(start, Eigen::Vector3d(0.01, 0.01, 0.01).asDiagonal());
  double worst = 0.0;
  for (const auto& s : run)
    worst = std::max(worst, PositionError(m.Update(s.odom, s.scan), s.truth));
  EXPECT_LT(worst, 0.3);
}

TEST(MarkovTest, RejectsBadScansAndOptions) {
  const OccupancyGrid grid = AsymmetricWorld();
  MarkovLocalizer m(grid, TestLaser(), {});
  m.ResetGlobal();
  LaserOptions other = TestLaser();
  other.beams = 360;
  try {
    m.Update({}, Laser(other).MakeScan());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("markov: scan has 360 beams"));
  }
  MarkovOptions o;
  o.xy_resolution = 0.05;  // finer than the 0.1 m grid
  EXPECT_THROW(MarkovLocalizer(grid, TestLaser(), o), InputError);
  o = {};
  o.angle_bins = 2;
  try {
    MarkovLocalizer bad(grid, TestLaser(), o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'angle_bins'"));
  }
  // A precomputed distance map of another resolution.
  auto dm = std::make_shared<const DistanceMap>(AsymmetricWorld(0.2), 2.0);
  EXPECT_THROW(MarkovLocalizer(grid, TestLaser(), {}, dm), InputError);
}

}  // namespace
}  // namespace annloc
