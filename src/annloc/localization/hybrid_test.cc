#include "annloc/localization/hybrid.h"

#include <cmath>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/localization/localization_test_helpers.h"
#include "annloc/localization/mcl.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

using ::testing::HasSubstr;
using testing_util::AsymmetricWorld;
using testing_util::NoisyOracle;
using testing_util::PositionError;
using testing_util::SimulateRun;
using testing_util::TestLaser;

constexpr int kKidnapAt = 100;
const Pose2D kKidnapTo{1.6, 2.0, 0.0};

// First step index >= 'from' after which the error stays below 'tol' for
// 10 steps, or -1.
int RecoveredAt(const std::vector<double>& err, int from, double tol) {
  for (int i = from; i + 10 <= static_cast<int>(err.size()); ++i) {
    bool ok = true;
    for (int j = i; j < i + 10; ++j) ok = ok && err[j] < tol;
    if (ok) return i;
  }
  return -1;
}

TEST(HybridTest, RecoversFromAKidnappingWithinAFewScans) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const Pose2D start{1.0, 1.0, kPi / 2};
  const auto run = SimulateRun(grid, lo, start, 220, 41, {}, kKidnapAt, kKidnapTo);
  // The network stand-in: 15 cm / 5 degrees, and 10 % garbage.
  NoisyOracle oracle(grid, 0.15, DegToRad(5), 0.1, 42);
  HybridOptions ho;
  ho.mcl.max_particles = 1000;
  ho.mcl.seed = 43;
  HybridLocalizer hybrid(grid, lo, ho, &oracle);
  // Plain MCL with the same budget and AMCL's suggested recovery alphas.
  MclOptions mo = ho.mcl;
  mo.recovery_alpha_slow = 0.001;
  mo.recovery_alpha_fast = 0.1;
  MclLocalizer mcl(grid, lo, mo);
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.01, 0.01, 0.005).asDiagonal();
  hybrid.Reset(start, cov);
  mcl.Reset(start, cov);
  std::vector<double> eh, em;
  for (const auto& s : run) {
    oracle.set_truth(s.truth);
    eh.push_back(PositionError(hybrid.Update(s.odom, s.scan), s.truth));
    em.push_back(PositionError(mcl.Update(s.odom, s.scan), s.truth));
  }
  // Both track before the kidnapping.
  for (int i = 5; i < kKidnapAt; ++i) {
    ASSERT_LT(eh[i], 0.3) << i;
    ASSERT_LT(em[i], 0.3) << i;
  }
  // Right after it both are metres off.
  EXPECT_GT(eh[kKidnapAt], 1.0);
  EXPECT_GT(em[kKidnapAt], 1.0);
  // The hybrid is back within 10 steps (about 5 filter updates at
  // update_min_d = 0.2 m and 0.1 m per step) and stays there.
  const int rh = RecoveredAt(eh, kKidnapAt, 0.3);
  ASSERT_GE(rh, 0);
  EXPECT_LE(rh - kKidnapAt, 10);
  // Plain MCL, same particles: not within 10 steps, and later if at all.
  EXPECT_GT(em[kKidnapAt + 10], 1.0);
  const int rm = RecoveredAt(em, kKidnapAt, 0.3);
  EXPECT_TRUE(rm < 0 || rm > rh) << rm;
  EXPECT_GT(hybrid.hybrid_stats().injections, 0);
}

TEST(HybridTest, LocalizesGloballyInAFewUpdatesWithFewParticles) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const auto run = SimulateRun(grid, lo, {1.0, 1.0, kPi / 2}, 60, 44);
  NoisyOracle oracle(grid, 0.15, DegToRad(5), 0.0, 45);
  HybridOptions ho;
  ho.mcl.max_particles = 500;
  ho.mcl.seed = 46;
  HybridLocalizer hybrid(grid, lo, ho, &oracle);
  hybrid.ResetGlobal();
  std::vector<double> err;
  for (const auto& s : run) {
    oracle.set_truth(s.truth);
    err.push_back(PositionError(hybrid.Update(s.odom, s.scan), s.truth));
  }
  const int r = RecoveredAt(err, 0, 0.25);
  ASSERT_GE(r, 0);
  EXPECT_LE(r, 6);
}

TEST(HybridTest, GarbageMeasurementsDoNotDisturbTracking) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const Pose2D start{1.0, 1.0, kPi / 2};
  const auto run = SimulateRun(grid, lo, start, 200, 47);
  NoisyOracle oracle(grid, 0.15, DegToRad(5), 0.3, 48);  // 30 % garbage
  HybridOptions ho;
  ho.mcl.seed = 49;
  HybridLocalizer hybrid(grid, lo, ho, &oracle);
  hybrid.Reset(start, Eigen::Vector3d(0.01, 0.01, 0.005).asDiagonal());
  double worst = 0.0;
  for (const auto& s : run) {
    oracle.set_truth(s.truth);
    worst = std::max(worst, PositionError(hybrid.Update(s.odom, s.scan), s.truth));
  }
  EXPECT_LT(worst, 0.25);
  EXPECT_GT(oracle.garbage_count(), 10);
  EXPECT_GT(hybrid.hybrid_stats().injections, 0);  // garbage disagrees
}

TEST(HybridTest, NeedsASourceAndValidOptions) {
  const OccupancyGrid grid = AsymmetricWorld();
  try {
    HybridLocalizer h(grid, TestLaser(), {}, nullptr);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("source"));
  }
  NoisyOracle oracle(grid, 0.1, 0.1, 0.0, 1);
  HybridOptions ho;
  ho.proposal_fraction = 0.0;
  EXPECT_THROW(HybridLocalizer(grid, TestLaser(), ho, &oracle), InputError);
}

}  // namespace
}  // namespace annloc
