#include "annloc/localization/mcl.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/localization/dead_reckoning.h"
#include "annloc/localization/localization_test_helpers.h"
#include "annloc/sim/crowd.h"
#include "annloc/sim/free_space.h"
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

LaserScan NoReturnScan(const LaserOptions& lo) { return Laser(lo).MakeScan(); }

TEST(MclTest, MotionUpdateHasTheVariancesOfTable56) {
  // A scan without returns carries no information, so after one update the
  // particles are exactly draws of sample_motion_model_odometry. For u =
  // (rot1 0, trans 1, rot2 0) from (2, 3, 0): x - 3 ~ N(0, alpha3) to first
  // order, y - 3 ~ N(0, alpha2) (rot1 noise times trans), theta ~ N(0,
  // 2 alpha2). With N = 20000 the sample variance has relative standard
  // deviation sqrt(2 / N) = 1 %; tolerance 6 % = 6 sigma (false alarm < 1e-8
  // per check).
  const OccupancyGrid grid = AsymmetricWorld();
  MclOptions o;
  o.min_particles = o.max_particles = 20000;
  o.kld_sampling = false;
  o.motion = {0.01, 0.004, 0.02, 0.003};
  o.update_min_d = 0.0;
  MclLocalizer mcl(grid, TestLaser(), o);
  mcl.Reset({2.0, 3.0, 0.0}, Eigen::Matrix3d::Zero());
  mcl.Update({{0, 0, 0}, {0, 0, 0}}, NoReturnScan(TestLaser()));  // forced first update
  mcl.Update({{5, 5, 1.0}, {5 + std::cos(1.0), 5 + std::sin(1.0), 1.0}}, NoReturnScan(TestLaser()));
  ASSERT_TRUE(mcl.stats().filter_updated);
  const PoseMoments m = WeightedPoseMoments(mcl.particles(), {});
  EXPECT_NEAR(m.mean.x, 3.0, 0.01);
  EXPECT_NEAR(m.mean.y, 3.0, 0.01);
  EXPECT_NEAR(m.covariance(0, 0), 0.02, 0.06 * 0.02);
  EXPECT_NEAR(m.covariance(1, 1), 0.004, 0.06 * 0.004);
  EXPECT_NEAR(m.covariance(2, 2), 2 * 0.004, 0.06 * 0.008);
  // rot1 and rot2 share alpha2 * trans^2 but are independent; theta and y
  // covary through rot1: cov(y, theta) = alpha2.
  EXPECT_NEAR(m.covariance(1, 2), 0.004, 0.1 * 0.004);
}

TEST(MclTest, UpdatesOnlyAfterUpdateMinDOrAOrWhenForced) {
  const OccupancyGrid grid = AsymmetricWorld();
  MclOptions o;
  o.max_particles = 500;
  MclLocalizer mcl(grid, TestLaser(), o);
  const LaserScan scan = NoReturnScan(TestLaser());
  mcl.Reset({2.0, 3.0, 0.0}, Eigen::Matrix3d::Identity() * 0.01);
  mcl.Update({{0, 0, 0}, {0.05, 0, 0}}, scan);
  EXPECT_TRUE(mcl.stats().filter_updated);  // first scan after a reset
  const PoseEstimate e = mcl.estimate();
  const PoseEstimate moved = mcl.Update({{0, 0, 0}, {0.1, 0, 0}}, scan);
  EXPECT_FALSE(mcl.stats().filter_updated);
  // The estimate follows odometry in between.
  EXPECT_NEAR(moved.pose.x, (e.pose * Pose2D{0.1, 0, 0}).x, 1e-9);
  mcl.Update({{0, 0, 0}, {0.15, 0, 0}}, scan);  // 0.25 m in total
  EXPECT_TRUE(mcl.stats().filter_updated);
  mcl.Update({{0, 0, 0}, {0, 0, 0.3}}, scan);
  EXPECT_FALSE(mcl.stats().filter_updated);
  mcl.Update({{0, 0, 0}, {0, 0, 0.3}}, scan);  // 0.6 rad > pi/6
  EXPECT_TRUE(mcl.stats().filter_updated);
  mcl.ForceUpdate();
  mcl.Update({{0, 0, 0}, {0, 0, 0}}, scan);
  EXPECT_TRUE(mcl.stats().filter_updated);
}

TEST(MclTest, TracksASimulatedRun) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const Pose2D start{1.0, 1.0, kPi / 2};
  const std::vector<testing_util::Step> run = SimulateRun(grid, lo, start, 400, 11);
  MclOptions o;
  o.seed = 5;
  MclLocalizer mcl(grid, lo, o);
  DeadReckoning dr(lo, {});
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.01, 0.01, 0.005).asDiagonal();
  mcl.Reset(start, cov);
  dr.Reset(start, cov);
  double sum2 = 0.0, worst = 0.0, worst_heading = 0.0, dr_final = 0.0;
  for (const auto& s : run) {
    const PoseEstimate e = mcl.Update(s.odom, s.scan);
    dr_final = PositionError(dr.Update(s.odom, s.scan), s.truth);
    ASSERT_TRUE(e.valid);
    const double err = PositionError(e, s.truth);
    sum2 += err * err;
    worst = std::max(worst, err);
    worst_heading = std::max(worst_heading, HeadingError(e, s.truth));
  }
  const double rms = std::sqrt(sum2 / run.size());
  EXPECT_LT(rms, 0.08);
  EXPECT_LT(worst, 0.25);
  EXPECT_LT(worst_heading, DegToRad(8));
  EXPECT_GT(dr_final, 2 * rms);  // odometry alone drifts
  // KLD-sampling shrinks the set while tracking.
  EXPECT_LT(mcl.stats().particles, 1000u);
  EXPECT_GE(mcl.stats().particles, static_cast<size_t>(o.min_particles));
}

// SimulateRun's scans re-cast with 'people' random-walking people (radius
// 0.25 m, 1.2 m/s, 0.1 s per step) that the map does not show; people never
// start within 1 m of the robot's first pose.
std::vector<testing_util::Step> CrowdedRun(const OccupancyGrid& grid, const LaserOptions& lo,
                                           const Pose2D& start, int steps, int people,
                                           uint64_t seed, int* occluded_beams) {
  std::vector<testing_util::Step> run = testing_util::SimulateRun(grid, lo, start, steps, seed);
  const FreeSpace free_space(grid);
  Rng rng(seed + 1000);
  std::vector<PersonOptions> crowd_options(people);
  for (PersonOptions& p : crowd_options) {
    do {
      p.start = {Uniform(rng, 0.5, 7.5), Uniform(rng, 0.5, 5.5)};
    } while (!free_space.DiscIsFree(p.start, p.radius + 0.05) ||
             (p.start - start.translation()).norm() < 1.0);
  }
  Crowd crowd(free_space, crowd_options, seed + 2000);
  const RayCaster caster(grid);
  const Laser laser(lo);
  *occluded_beams = 0;
  for (testing_util::Step& s : run) {
    const std::vector<Disc> discs = crowd.Discs();
    const LaserScan clear = s.scan;
    laser.ScanInto(caster, s.truth, &rng, s.scan.ranges.data(), discs);
    for (size_t i = 0; i < clear.size(); ++i) {
      *occluded_beams += s.scan.ranges[i] < clear.ranges[i] - 0.1f;
    }
    crowd.Step(0.1);
  }
  return run;
}

// Median and 95th-percentile position error (m) of MCL over 'run'.
std::pair<double, double> TrackingErrors(const OccupancyGrid& grid, const LaserOptions& lo,
                                         const Pose2D& start,
                                         const std::vector<testing_util::Step>& run,
                                         const MclOptions& o) {
  MclLocalizer mcl(grid, lo, o);
  mcl.Reset(start, Eigen::Vector3d(0.01, 0.01, 0.005).asDiagonal());
  std::vector<double> errors;
  for (const auto& s : run) {
    const PoseEstimate e = mcl.Update(s.odom, s.scan);
    EXPECT_TRUE(e.valid);
    errors.push_back(PositionError(e, s.truth));
  }
  std::sort(errors.begin(), errors.end());
  return {errors[errors.size() / 2], errors[errors.size() * 95 / 100]};
}

TEST(MclTest, TracksAmongPeopleTheMapDoesNotShow) {
  // The likelihood field's z_rand term bounds what one beam ending on a
  // person costs (AMCL's likelihood_field; Thrun et al. 2005 section 6.4);
  // AMCL's beam skipping drops those beams altogether. 12 people in 48 m^2
  // is a dense crowd.
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const Pose2D start{1.0, 1.0, kPi / 2};
  int occluded = 0;
  const std::vector<testing_util::Step> run = CrowdedRun(grid, lo, start, 400, 12, 11, &occluded);
  // The people block a real share of the beams (of 400 x 180).
  EXPECT_GT(occluded, 400 * 180 / 20);
  MclOptions o;
  o.seed = 5;
  const auto [median, p95] = TrackingErrors(grid, lo, start, run, o);
  o.sensor.beam_skip = true;
  const auto [skip_median, skip_p95] = TrackingErrors(grid, lo, start, run, o);
  RecordProperty("median_mm", static_cast<int>(median * 1000));
  RecordProperty("p95_mm", static_cast<int>(p95 * 1000));
  RecordProperty("beam_skip_median_mm", static_cast<int>(skip_median * 1000));
  RecordProperty("beam_skip_p95_mm", static_cast<int>(skip_p95 * 1000));
  RecordProperty("occluded_beams", occluded);
  EXPECT_LT(median, 0.06);
  EXPECT_LT(p95, 0.15);
  EXPECT_LT(skip_median, 0.06);
  EXPECT_LT(skip_p95, 0.15);
}

TEST(MclTest, ConvergesGloballyFromAUniformStart) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const std::vector<testing_util::Step> run = SimulateRun(grid, lo, {1.0, 1.0, kPi / 2}, 250, 12);
  MclOptions o;
  // A fixed seed: from a uniform start MCL can also lock on the world's
  // near-twin under a half turn (6 m away), which augmented MCL does not
  // leave within the run (the case for the hybrid localizer).
  o.seed = 6;
  o.max_particles = 3000;  // a small budget for 40 m^2 x 360 degrees
  o.recovery_alpha_slow = 0.001;
  o.recovery_alpha_fast = 0.1;
  MclLocalizer mcl(grid, lo, o);
  mcl.ResetGlobal();
  EXPECT_EQ(mcl.particles().size(), 3000u);
  PoseEstimate e;
  int converged_at = -1;
  for (size_t i = 0; i < run.size(); ++i) {
    e = mcl.Update(run[i].odom, run[i].scan);
    if (converged_at < 0 && PositionError(e, run[i].truth) < 0.2) {
      converged_at = static_cast<int>(i);
    }
  }
  EXPECT_GE(converged_at, 0);
  EXPECT_LT(PositionError(e, run.back().truth), 0.15);
  EXPECT_LT(HeadingError(e, run.back().truth), DegToRad(5));
  EXPECT_GT(e.confidence, 0.5);
}

TEST(MclTest, BeamModelTracksToo) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const Pose2D start{1.0, 1.0, kPi / 2};
  const std::vector<testing_util::Step> run = SimulateRun(grid, lo, start, 150, 13);
  MclOptions o;
  o.seed = 7;
  o.max_particles = 1000;
  o.sensor.type = SensorModelType::kBeam;
  o.sensor.z_hit = 0.8;
  o.sensor.z_short = 0.1;
  o.sensor.z_max = 0.05;
  o.sensor.z_rand = 0.05;
  MclLocalizer mcl(grid, lo, o);
  mcl.Reset(start, Eigen::Vector3d(0.01, 0.01, 0.005).asDiagonal());
  double worst = 0.0;
  for (const auto& s : run)
    worst = std::max(worst, PositionError(mcl.Update(s.odom, s.scan), s.truth));
  EXPECT_LT(worst, 0.3);
}

TEST(MclTest, RejectsAScanOfTheWrongBeamCount) {
  const OccupancyGrid grid = AsymmetricWorld();
  MclLocalizer mcl(grid, TestLaser(), {});
  mcl.ResetGlobal();
  LaserOptions other = TestLaser();
  other.beams = 90;
  try {
    mcl.Update({}, NoReturnScan(other));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("scan has 90 beams, laser 'beams' is 180"));
  }
}

TEST(MclTest, OptionsValidateNamesTheKey) {
  const OccupancyGrid grid = AsymmetricWorld();
  MclOptions o;
  o.min_particles = 10;
  o.max_particles = 5;
  try {
    MclLocalizer mcl(grid, TestLaser(), o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'min_particles'"));
  }
  o = {};
  o.recovery_alpha_slow = 0.2;
  o.recovery_alpha_fast = 0.1;
  EXPECT_THROW(o.Validate(), InputError);
  o = {};
  o.resample_interval = 0;
  EXPECT_THROW(o.Validate(), InputError);
}

TEST(MclTest, SameSeedSameResult) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const auto run = SimulateRun(grid, lo, {1.0, 1.0, kPi / 2}, 40, 14);
  MclOptions o;
  o.max_particles = 300;
  MclLocalizer a(grid, lo, o), b(grid, lo, o);
  a.ResetGlobal();
  b.ResetGlobal();
  PoseEstimate ea, eb;
  for (const auto& s : run) {
    ea = a.Update(s.odom, s.scan);
    eb = b.Update(s.odom, s.scan);
  }
  EXPECT_EQ(ea.pose.x, eb.pose.x);
  EXPECT_EQ(ea.pose.theta, eb.pose.theta);
}

}  // namespace
}  // namespace annloc
