#include "annloc/sim/motion_model.h"

#include <cmath>

#include "annloc/common/error.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

TEST(OdometryDeltaTest, BetweenHandComputed) {
  // Quarter circle corner: from the origin facing +x to (1, 1) facing +y.
  OdometryDelta d = OdometryDelta::Between({0, 0, 0}, {1, 1, kPi / 2});
  EXPECT_NEAR(d.rot1, kPi / 4, 1e-12);
  EXPECT_NEAR(d.trans, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(d.rot2, kPi / 4, 1e-12);
  // Straight ahead along +y while facing +y.
  d = OdometryDelta::Between({1, 2, kPi / 2}, {1, 3, kPi / 2});
  EXPECT_NEAR(d.rot1, 0.0, 1e-12);
  EXPECT_NEAR(d.trans, 1.0, 1e-12);
  EXPECT_NEAR(d.rot2, 0.0, 1e-12);
  // Pure rotation: everything in rot2.
  d = OdometryDelta::Between({3, 4, 0.5}, {3, 4, 1.5});
  EXPECT_EQ(d.rot1, 0.0);
  EXPECT_EQ(d.trans, 0.0);
  EXPECT_NEAR(d.rot2, 1.0, 1e-12);
  // Sideways to the right: rot1 = -90 deg, then turn back.
  d = OdometryDelta::Between({0, 0, 0}, {0, -2, 0});
  EXPECT_NEAR(d.rot1, -kPi / 2, 1e-12);
  EXPECT_NEAR(d.trans, 2.0, 1e-12);
  EXPECT_NEAR(d.rot2, kPi / 2, 1e-12);
}

TEST(OdometryDeltaTest, ApplyToHandComputed) {
  const OdometryDelta d{kPi / 2, 2.0, -kPi / 2};
  const Pose2D p = d.ApplyTo({1, 1, kPi / 2});
  // Heading after rot1 is pi: two metres towards -x, then back to +y.
  EXPECT_NEAR(p.x, -1.0, 1e-12);
  EXPECT_NEAR(p.y, 1.0, 1e-12);
  EXPECT_NEAR(p.theta, kPi / 2, 1e-12);
}

TEST(OdometryDeltaTest, ApplyInvertsBetweenAndIsFrameInvariant) {
  Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    const Pose2D a{Uniform(rng, -5, 5), Uniform(rng, -5, 5), Uniform(rng, -kPi, kPi)};
    const Pose2D b{Uniform(rng, -5, 5), Uniform(rng, -5, 5), Uniform(rng, -kPi, kPi)};
    const OdometryDelta d = OdometryDelta::Between(a, b);
    const Pose2D c = d.ApplyTo(a);
    EXPECT_NEAR(c.x, b.x, 1e-9);
    EXPECT_NEAR(c.y, b.y, 1e-9);
    EXPECT_NEAR(AngleDiff(c.theta, b.theta), 0.0, 1e-9);
    // The same relative motion seen from another odometry frame.
    const Pose2D f{2.0, -1.0, 0.7};
    const OdometryDelta e = OdometryDelta::Between(f * a, f * b);
    EXPECT_NEAR(AngleDiff(e.rot1, d.rot1), 0.0, 1e-9);
    EXPECT_NEAR(e.trans, d.trans, 1e-9);
    EXPECT_NEAR(AngleDiff(e.rot2, d.rot2), 0.0, 1e-9);
  }
}

TEST(OdometryNoiseTest, ValidateRejectsNegativeAlpha) {
  OdometryNoise n;
  n.alpha3 = -0.1;
  EXPECT_THROW(n.Validate(), InputError);
  EXPECT_NO_THROW(OdometryNoise::None().Validate());
}

TEST(OdometryNoiseTest, NoNoiseIsExact) {
  Rng rng(1);
  const OdometryDelta d{0.3, 1.0, -0.2};
  const OdometryDelta s = SampleOdometryDelta(d, OdometryNoise::None(), rng);
  EXPECT_EQ(s.rot1, d.rot1);
  EXPECT_EQ(s.trans, d.trans);
  EXPECT_EQ(s.rot2, d.rot2);
}

// Over many seeds (one draw per seed, seeds DeriveSeed(2024, i)), the error
// of each component has mean 0 and the variance of Thrun's Table 5.6:
//   rot1: a1 rot1^2 + a2 trans^2, trans: a3 trans^2 + a4 (rot1^2 + rot2^2),
//   rot2: a1 rot2^2 + a2 trans^2.
// With N draws the sample mean has sd sigma / sqrt(N) and the sample
// variance sd ~ var * sqrt(2 / N) (Gaussian errors); each of the six checks
// allows 4.5 of those sds (two-sided false alarm 6.8e-6 each, < 5e-5 for
// the test; the seeds are fixed, so the outcome is deterministic).
TEST(OdometryNoiseTest, ErrorMeanAndVarianceMatchAlphaModel) {
  const OdometryNoise n{0.01, 0.02, 0.03, 0.04};
  const OdometryDelta d{0.3, 1.0, -0.2};
  const double var[3] = {0.01 * 0.09 + 0.02 * 1.0, 0.03 * 1.0 + 0.04 * (0.09 + 0.04),
                         0.01 * 0.04 + 0.02 * 1.0};
  constexpr int kN = 20000;
  double sum[3] = {0, 0, 0}, sum2[3] = {0, 0, 0};
  for (int i = 0; i < kN; ++i) {
    Rng rng(DeriveSeed(2024, i));
    const OdometryDelta s = SampleOdometryDelta(d, n, rng);
    const double e[3] = {s.rot1 - d.rot1, s.trans - d.trans, s.rot2 - d.rot2};
    for (int k = 0; k < 3; ++k) {
      sum[k] += e[k];
      sum2[k] += e[k] * e[k];
    }
  }
  for (int k = 0; k < 3; ++k) {
    const double mean = sum[k] / kN;
    const double sample_var = (sum2[k] - kN * mean * mean) / (kN - 1);
    EXPECT_NEAR(mean, 0.0, 4.5 * std::sqrt(var[k] / kN)) << "component " << k;
    EXPECT_NEAR(sample_var, var[k], 4.5 * var[k] * std::sqrt(2.0 / kN)) << "component " << k;
  }
}

TEST(MotionModelTest, SampleIsReproducibleAndNoiseFreeSampleIsExact) {
  const Pose2D o0{0, 0, 0}, o1{0.5, 0.1, 0.2}, x0{3, 4, 1.0};
  Rng a(5), b(5);
  const Pose2D s1 = SampleMotionModelOdometry(o0, o1, x0, OdometryNoise{}, a);
  const Pose2D s2 = SampleMotionModelOdometry(o0, o1, x0, OdometryNoise{}, b);
  EXPECT_EQ(s1.x, s2.x);
  EXPECT_EQ(s1.theta, s2.theta);
  Rng c(5);
  const Pose2D exact = SampleMotionModelOdometry(o0, o1, x0, OdometryNoise::None(), c);
  const Pose2D want = x0 * Between(o0, o1);
  EXPECT_NEAR(exact.x, want.x, 1e-12);
  EXPECT_NEAR(exact.y, want.y, 1e-12);
  EXPECT_NEAR(AngleDiff(exact.theta, want.theta), 0.0, 1e-12);
}

TEST(MotionModelTest, DensityPeaksAtTheOdometryMotion) {
  const OdometryNoise n{0.01, 0.02, 0.03, 0.04};
  const Pose2D o0{0, 0, 0}, o1{1.0, 0.3, 0.2}, x0{2, 1, 0.5};
  const Pose2D best = x0 * Between(o0, o1);
  const double peak = MotionModelOdometryProbability(o0, o1, x0, best, n);
  EXPECT_GT(peak, 0.0);
  for (const Pose2D& dp :
       {Pose2D{0.05, 0, 0}, Pose2D{0, 0.05, 0}, Pose2D{0, 0, 0.05}, Pose2D{-0.05, 0.05, -0.05}}) {
    const Pose2D off{best.x + dp.x, best.y + dp.y, best.theta + dp.theta};
    EXPECT_LT(MotionModelOdometryProbability(o0, o1, x0, off, n), peak);
  }
  // Far away the density vanishes.
  EXPECT_LT(MotionModelOdometryProbability(o0, o1, x0, {10, 10, 0}, n), 1e-12 * peak);
}

// In the (rot1, trans, rot2) coordinates the density is a product of three
// normal densities, so it integrates to 1 over +-6 sigma (midpoint rule,
// 40^3 cells; expected 1 - 6e-9 minus the discretisation error < 1e-3).
TEST(MotionModelTest, DensityIntegratesToOneInDeltaCoordinates) {
  // Small enough noise that trans stays positive over +-6 sigma.
  const OdometryNoise n{0.005, 0.001, 0.005, 0.001};
  const Pose2D o0{0, 0, 0}, x0{0, 0, 0};
  const OdometryDelta u{0.3, 1.0, -0.2};
  const Pose2D o1 = u.ApplyTo(o0);
  const double sd[3] = {std::sqrt(0.005 * 0.09 + 0.001), std::sqrt(0.005 + 0.001 * 0.13),
                        std::sqrt(0.005 * 0.04 + 0.001)};
  constexpr int kCells = 40;
  double h[3];
  for (int k = 0; k < 3; ++k) h[k] = 12.0 * sd[k] / kCells;
  double total = 0.0;
  for (int i = 0; i < kCells; ++i) {
    for (int j = 0; j < kCells; ++j) {
      for (int k = 0; k < kCells; ++k) {
        const OdometryDelta h_delta{u.rot1 - 6 * sd[0] + (i + 0.5) * h[0],
                                    u.trans - 6 * sd[1] + (j + 0.5) * h[1],
                                    u.rot2 - 6 * sd[2] + (k + 0.5) * h[2]};
        const Pose2D x1 = h_delta.ApplyTo(x0);
        total += MotionModelOdometryProbability(o0, o1, x0, x1, n) * h[0] * h[1] * h[2];
      }
    }
  }
  EXPECT_NEAR(total, 1.0, 1e-3);
}

}  // namespace
}  // namespace annloc
