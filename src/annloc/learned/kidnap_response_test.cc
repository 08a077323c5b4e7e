#include "annloc/learned/kidnap_response.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "annloc/common/error.h"

namespace annloc {
namespace {

// A straight drive along x, 1 m per scan, odometry = truth + 0.5 m in y.
std::vector<ScanStep> Line(int n) {
  std::vector<ScanStep> d(n);
  for (int i = 0; i < n; ++i) {
    d[i].time = 0.1 * i;
    d[i].truth = {static_cast<double>(i), 0.0, 0.0};
    d[i].odometry = {static_cast<double>(i), 0.5, 0.0};
  }
  return d;
}

TEST(SpliceKidnapsTest, JumpsToTheFarthestScanWithNoOdometryMotion) {
  // 20 scans, segments of 4: after scans 0-3 the farthest scan that leaves a
  // whole segment is 16 (16 + 4 <= 20), 13 m away; after 16-19 it is 0.
  const KidnappedDrive k = SpliceKidnaps(Line(20), 4, 2, 0.1, 2.0);
  ASSERT_EQ(k.steps.size(), 12u);
  EXPECT_EQ(k.kidnap_at, (std::vector<size_t>{4, 8}));
  EXPECT_EQ(k.jump_m, (std::vector<double>{13.0, 19.0}));
  EXPECT_EQ(k.steps[4].truth.x, 16.0);
  EXPECT_EQ(k.steps[8].truth.x, 0.0);
  // Odometry: carried over the jump, then the drive's relative motion.
  EXPECT_EQ(k.steps[4].odometry.x, k.steps[3].odometry.x);
  EXPECT_DOUBLE_EQ(k.steps[5].odometry.x, k.steps[4].odometry.x + 1.0);
  EXPECT_DOUBLE_EQ(k.steps[5].odometry.y, 0.5);
  for (size_t i = 0; i < k.steps.size(); ++i) EXPECT_NEAR(k.steps[i].time, 0.1 * i, 1e-12);
  // Nowhere far enough: an error, not a short jump.
  EXPECT_THROW(SpliceKidnaps(Line(20), 4, 1, 0.1, 100.0), InputError);
}

TEST(MeasureKidnapResponsesTest, ConfidenceDropAndRecovery) {
  // One kidnap at scan 10 of 30, segment 10.
  KidnappedDrive k;
  k.steps.resize(30);
  k.kidnap_at = {10};
  k.jump_m = {5.0};
  std::vector<double> err(30, 0.1), conf(30, 0.9);
  conf[10] = 0.2;
  conf[11] = 0.1;
  conf[12] = 0.5;
  for (int i = 10; i < 14; ++i) err[i] = 3.0;  // recovered from scan 14 on
  for (int i = 20; i < 30; ++i) conf[i] = 0.8;
  const std::vector<KidnapResponse> r = MeasureKidnapResponses(k, err, conf, 10, {0.5, 5});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].scan, 10u);
  EXPECT_EQ(r[0].jump_m, 5.0);
  EXPECT_DOUBLE_EQ(r[0].confidence_before, 0.9);  // scans 5-9
  EXPECT_EQ(r[0].confidence_first_after, 0.2);
  EXPECT_EQ(r[0].confidence_min_after, 0.1);         // min over 10-12
  EXPECT_DOUBLE_EQ(r[0].confidence_recovered, 0.8);  // mean over 20-29
  EXPECT_EQ(r[0].scans_to_recover, 4.0);
  // An error that never holds below the bound for 5 scans: NaN.
  for (int i = 14; i < 30; i += 4) err[i] = 3.0;
  EXPECT_TRUE(std::isnan(MeasureKidnapResponses(k, err, conf, 10, {0.5, 5})[0].scans_to_recover));
}

}  // namespace
}  // namespace annloc
