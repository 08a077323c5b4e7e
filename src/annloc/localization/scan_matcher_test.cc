#include "annloc/localization/scan_matcher.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "annloc/localization/localization_test_helpers.h"
#include "annloc/sensor/ray_caster.h"

namespace annloc {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Scans simulated (1 cm noise) at 40 seeded poses of the asymmetric world,
// matched from starts up to 0.3 m and 0.1 rad off: the refined poses are
// within the map's cell size (5 cm) of the truth, for a 360-degree and a
// 180-degree laser, and the start's error is far larger.
TEST(ScanMatcherTest, RefinesNearbyStartsToTheTruePose) {
  const OccupancyGrid grid = testing_util::AsymmetricWorld(0.05);
  const RayCaster caster(grid);
  for (const double fov_deg : {360.0, 180.0}) {
    LaserOptions lo = testing_util::TestLaser();
    lo.fov = DegToRad(fov_deg);
    lo.beams = fov_deg == 360.0 ? 360 : 181;
    const Laser laser(lo);
    const ScanMatcher matcher(grid, lo);
    Rng rng(7);
    std::vector<double> before, after, turn;
    int accepted = 0;
    while (before.size() < 40) {
      const Pose2D truth{Uniform(rng, 0.5, 7.5), Uniform(rng, 0.5, 5.5), Uniform(rng, -kPi, kPi)};
      if (!grid.IsFreeAt(truth.translation())) continue;
      const LaserScan scan = laser.Scan(caster, truth, &rng);
      const Pose2D start{truth.x + Uniform(rng, -0.3, 0.3), truth.y + Uniform(rng, -0.3, 0.3),
                         NormalizeAngle(truth.theta + Uniform(rng, -0.1, 0.1))};
      const ScanMatch m = matcher.Refine(start, scan.ranges);
      accepted += m.accepted;
      before.push_back(Distance(start, truth));
      after.push_back(Distance(m.pose, truth));
      turn.push_back(std::abs(AngleDiff(m.pose.theta, truth.theta)));
    }
    EXPECT_LT(Median(after), 0.02) << fov_deg;
    EXPECT_LT(Median(turn), 0.01) << fov_deg;
    EXPECT_GT(Median(before), 5 * Median(after)) << fov_deg;
    EXPECT_GE(accepted, 36) << fov_deg;
  }
}

// A start at the true pose stays within a centimetre; with 0 iterations the
// start is returned as it is; a start whose scan fits nowhere near (outside
// the map) is kept; bad options name their field.
TEST(ScanMatcherTest, KeepsTheStartWhenThereIsNothingToFit) {
  const OccupancyGrid grid = testing_util::AsymmetricWorld(0.05);
  const RayCaster caster(grid);
  const LaserOptions lo = testing_util::TestLaser();
  const Laser laser(lo);
  Rng rng(3);
  const Pose2D truth{1.2, 1.1, 0.4};
  const LaserScan scan = laser.Scan(caster, truth, &rng);
  const ScanMatcher matcher(grid, lo);
  EXPECT_LT(Distance(matcher.Refine(truth, scan.ranges).pose, truth), 0.01);
  ScanMatcherOptions off;
  off.iterations = 0;
  const Pose2D start{1.4, 1.0, 0.3};
  const ScanMatch kept = ScanMatcher(grid, lo, off).Refine(start, scan.ranges);
  EXPECT_FALSE(kept.accepted);
  EXPECT_EQ(kept.pose.x, start.x);
  const Pose2D outside{40.0, 40.0, 0.0};
  const ScanMatch away = matcher.Refine(outside, scan.ranges);
  EXPECT_FALSE(away.accepted);
  EXPECT_EQ(away.pose.x, outside.x);
  EXPECT_EQ(away.inliers, 0.0);
  EXPECT_THROW(matcher.Refine(truth, std::vector<float>(5, 1.0f)), InputError);
  ScanMatcherOptions bad;
  bad.gate_last_m = 2 * bad.gate_first_m;
  try {
    ScanMatcher m(grid, lo, bad);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scan_matcher.gate_last_m"), std::string::npos);
  }
  bad = {};
  bad.min_inliers = 1.5;
  EXPECT_THROW(ScanMatcher(grid, lo, bad), InputError);
}

// The interpolated distance is the distance field at cell centres and its
// gradient matches central differences between them.
TEST(ScanMatcherTest, InterpolatedDistanceHasTheFieldsGradient) {
  const OccupancyGrid grid = testing_util::AsymmetricWorld(0.05);
  const ScanMatcher matcher(grid, testing_util::TestLaser());
  const DistanceMap field(grid, matcher.options().gate_first_m + 0.1);
  const Eigen::Vector2d c = grid.CellCenter({20, 20});
  EXPECT_NEAR(matcher.WallDistance(c.x(), c.y()), std::min(field.At({20, 20}), 0.6), 1e-9);
  Rng rng(5);
  for (int k = 0; k < 50; ++k) {
    const double x = Uniform(rng, 0.3, 7.7), y = Uniform(rng, 0.3, 5.7), h = 1e-4;
    double gx = 0, gy = 0;
    const double d = matcher.WallDistance(x, y, &gx, &gy);
    if (d >= matcher.options().gate_first_m - 0.1) continue;  // capped: no gradient
    const double nx = (matcher.WallDistance(x + h, y) - matcher.WallDistance(x - h, y)) / (2 * h);
    const double ny = (matcher.WallDistance(x, y + h) - matcher.WallDistance(x, y - h)) / (2 * h);
    EXPECT_NEAR(gx, nx, 1e-3) << x << " " << y;
    EXPECT_NEAR(gy, ny, 1e-3) << x << " " << y;
  }
}

}  // namespace
}  // namespace annloc
