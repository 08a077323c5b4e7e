#include "annloc/learned/log_evaluation.h"

#include <cmath>
#include <limits>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Whole segments go to the test set: with 10 segments of 10 scans and
// every 5th from offset 2, scans 20..29 and 70..79.
TEST(LogEvaluationTest, SegmentSplitHoldsOutWholeSegments) {
  const SegmentSplitResult s = SegmentSplit(100, 10, 5, 2);
  ASSERT_EQ(s.test.size(), 20u);
  EXPECT_EQ(s.train.size(), 80u);
  for (size_t k = 0; k < 10; ++k) {
    EXPECT_EQ(s.test[k], 20 + k);
    EXPECT_EQ(s.test[10 + k], 70 + k);
  }
  EXPECT_THROW(SegmentSplit(5, 6, 5, 2), InputError);
  EXPECT_THROW(SegmentSplit(100, 10, 5, 5), InputError);
}

TEST(LogEvaluationTest, ClipScanTurnsFarReadingsIntoNoReturns) {
  LaserScan scan;
  scan.max_range = 30.0;
  scan.ranges = {1.0f, 19.5f, 25.0f, 30.0f};
  const LaserScan c = ClipScan(scan, 20.0);
  EXPECT_EQ(c.max_range, 20.0);
  EXPECT_EQ(c.ranges, (std::vector<float>{1.0f, 19.5f, 20.0f, 20.0f}));
  EXPECT_EQ(ClipScan(scan, 50.0).max_range, 30.0);
}

TEST(LogEvaluationTest, NoReturnFractionCountsReadingsAtMaxRange) {
  std::vector<PosedScan> scans(2);
  scans[0].scan.max_range = 10.0;
  scans[0].scan.ranges = {1.0f, 10.0f, 3.0f, 12.0f};
  scans[1].scan.max_range = 5.0;
  scans[1].scan.ranges = {5.0f, 1.0f, 2.0f, 3.0f};
  EXPECT_DOUBLE_EQ(NoReturnFraction(scans), 3.0 / 8.0);
  EXPECT_EQ(NoReturnFraction({}), 0.0);
}

// Odometry in its own frame (rotated by 90 degrees and shifted) maps onto
// the reference frame from the first pose: a 1 m step along the odometry's
// heading is a 1 m step along the first reference heading.
TEST(LogEvaluationTest, DeadReckoningPosesStartAtTheFirstReferencePose) {
  ReferenceLog log;
  log.scans.resize(3);
  log.scans[0].robot_pose = {2.0, 1.0, 0.0};
  log.raw_odometry = {{5.0, 5.0, kPi / 2}, {5.0, 6.0, kPi / 2}, {5.0, 6.0, kPi}};
  const std::vector<Pose2D> dr = DeadReckoningPoses(log);
  ASSERT_EQ(dr.size(), 3u);
  EXPECT_NEAR(dr[0].x, 2.0, 1e-12);
  EXPECT_NEAR(dr[0].y, 1.0, 1e-12);
  EXPECT_NEAR(dr[1].x, 3.0, 1e-12);
  EXPECT_NEAR(dr[1].y, 1.0, 1e-12);
  EXPECT_NEAR(dr[2].x, 3.0, 1e-12);
  EXPECT_NEAR(std::abs(NormalizeAngle(dr[2].theta - kPi / 2)), 0.0, 1e-12);
  log.raw_odometry.pop_back();
  EXPECT_THROW(DeadReckoningPoses(log), InputError);
}

// The first repeat keeps the poses; later ones stay within the jitter, with
// the headings unchanged; the same seed gives the same poses.
TEST(LogEvaluationTest, JitteredPosesRepeatWithinTheJitter) {
  const std::vector<Pose2D> poses = {{1.0, 2.0, 0.5}, {3.0, 4.0, -1.0}};
  Rng rng(7), again(7);
  std::vector<Pose2D> out, out2;
  JitteredPoses(poses, 3, 0.1, rng, out);
  JitteredPoses(poses, 3, 0.1, again, out2);
  ASSERT_EQ(out.size(), 6u);
  for (size_t i = 0; i < out.size(); ++i) {
    const Pose2D& p = poses[i % 2];
    if (i < 2) {
      EXPECT_EQ(out[i].x, p.x);
      EXPECT_EQ(out[i].y, p.y);
    }
    EXPECT_LE(std::abs(out[i].x - p.x), 0.1);
    EXPECT_LE(std::abs(out[i].y - p.y), 0.1);
    EXPECT_EQ(out[i].theta, p.theta);
    EXPECT_EQ(out[i].x, out2[i].x);
    EXPECT_EQ(out[i].y, out2[i].y);
  }
}

// Two segments of four scans; the map-free errors are set only where the
// networks never trained (NaN elsewhere), so only those scans count.
TEST(LogEvaluationTest, CompareBySegmentTakesMediansOfEvaluatedScans) {
  const std::vector<double> time = {0, 1, 2, 3, 4, 5, 6, 7};
  const std::vector<double> dr = {1, 1, 1, 1, 0.1, 0.1, 0.1, 0.1};
  MapFreeEvaluation e;
  e.ensemble_error_m = {0.5, 0.2, kNaN, 0.3, 0.4, 0.5, 0.6, kNaN};
  e.best_error_m = {0.1, 0.1, kNaN, 0.1, 0.2, 0.2, 0.2, kNaN};
  e.simulated_error_m.assign(8, kNaN);
  e.sequence_error_m = {kNaN, 0.05, kNaN, 0.05, 0.05, 0.05, 0.05, kNaN};
  e.sequence_best_error_m = e.best_error_m;
  const std::vector<SegmentComparisonRow> rows = CompareBySegment(time, dr, e, 2, 2, 1);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].segment, 0);
  EXPECT_FALSE(rows[0].held_out);
  EXPECT_EQ(rows[0].scans, 3u);
  EXPECT_DOUBLE_EQ(rows[0].t0_s, 0.0);
  EXPECT_DOUBLE_EQ(rows[0].t1_s, 3.0);
  EXPECT_DOUBLE_EQ(rows[0].ensemble_m, 0.3);
  EXPECT_DOUBLE_EQ(rows[0].dead_reckoning_m, 1.0);
  EXPECT_TRUE(rows[0].ensemble_wins);
  EXPECT_FALSE(rows[0].simulated_m.has_value());
  ASSERT_TRUE(rows[0].sequence_m.has_value());
  EXPECT_DOUBLE_EQ(*rows[0].sequence_m, 0.05);
  EXPECT_TRUE(rows[1].held_out);
  EXPECT_EQ(rows[1].scans, 3u);
  EXPECT_DOUBLE_EQ(rows[1].ensemble_m, 0.5);
  EXPECT_FALSE(rows[1].ensemble_wins);
  EXPECT_TRUE(rows[1].sequence_wins);
}

// The hybrid's filter takes MCL's models and gates but its own budget.
TEST(LogEvaluationTest, LogLocalizerOptionsShareTheModelsNotTheBudget) {
  MclOptions mcl;
  mcl.min_particles = 2000;
  mcl.motion = {0.2, 0.3, 0.4, 0.5};
  mcl.sensor.max_beams = 60;
  mcl.update_min_d = 0.0;
  const LocalizerOptions lo = LogLocalizerOptions(mcl, 5000, 20000, 1000, 20, 0.25);
  EXPECT_EQ(lo.mcl.max_particles, 5000);
  EXPECT_EQ(lo.mcl.global_particles, 20000);
  EXPECT_EQ(lo.hybrid.mcl.max_particles, 1000);
  EXPECT_EQ(lo.hybrid.mcl.min_particles, 1000);
  EXPECT_EQ(lo.hybrid.mcl.global_particles, 20000);
  EXPECT_EQ(lo.hybrid.mcl.sensor.max_beams, 60);
  EXPECT_EQ(lo.hybrid.mcl.motion.alpha4, 0.5);
  EXPECT_EQ(lo.hybrid.settle_updates, 20);
  EXPECT_EQ(lo.hybrid.wake_likelihood_ratio, 0.25);
}

}  // namespace
}  // namespace annloc
