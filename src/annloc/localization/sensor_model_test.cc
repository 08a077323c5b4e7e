#include "annloc/localization/sensor_model.h"

#include <cmath>
#include <memory>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/localization/localization_test_helpers.h"
#include "annloc/localization/mcl.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

using ::testing::HasSubstr;

TEST(SensorModelTest, LikelihoodFieldBeamMatchesTable63) {
  // z_hit * prob(dist, sigma_hit) + z_random / z_max with AMCL's ROS 1
  // defaults: 0.95 * exp(-0.1^2 / (2 * 0.2^2)) / (sqrt(2 pi) * 0.2)
  // + 0.05 / 8 = 0.95 * 0.8824969 / 0.5013257 + 0.00625 = 1.6785603.
  SensorModelOptions o;
  EXPECT_NEAR(LikelihoodFieldBeamProbability(0.1, o, 8.0), 1.6785603, 1e-6);
  // Far from everything only the random term is left.
  EXPECT_NEAR(LikelihoodFieldBeamProbability(10.0, o, 8.0), 0.05 / 8, 1e-12);
}

TEST(SensorModelTest, BeamModelMatchesTable61) {
  SensorModelOptions o;  // z_hit .95, z_short .1, z_max .05, z_rand .05
  // z = 3.9, z* = 4, sigma 0.2, lambda 0.1, z_max 8:
  // p_hit = eta N(-0.1; 0, 0.04) = 1.7603266 (eta = 1 to 1e-15 here),
  // p_short = 0.1 e^-0.39 / (1 - e^-0.4) = 0.2053679, p_rand = 1/8:
  // p = 0.95 * 1.7603266 + 0.1 * 0.2053679 + 0.05 * 0.125 = 1.6990971.
  EXPECT_NEAR(BeamModelProbability(3.9, 4.0, o, 8.0), 1.6990971, 1e-6);
  // Beyond z* there is no "short" term.
  const double p_hit_42 = std::exp(-0.5) / (std::sqrt(2 * kPi) * 0.2);
  EXPECT_NEAR(BeamModelProbability(4.2, 4.0, o, 8.0), 0.95 * p_hit_42 + 0.05 / 8, 1e-9);
  // A max-range reading: the point mass z_max (+ the hit tail, ~0 here).
  EXPECT_NEAR(BeamModelProbability(8.0, 4.0, o, 8.0), 0.05, 1e-9);
  // eta normalises the hit Gaussian when z* is near z_max: at z* = z_max
  // half the Gaussian is cut, eta = 2.
  EXPECT_NEAR(BeamModelProbability(8.0 - 1e-12, 8.0, o, 8.0),
              0.95 * 2.0 / (std::sqrt(2 * kPi) * 0.2) +
                  0.1 * 0.1 * std::exp(-0.8) / (1 - std::exp(-0.8)) + 0.05 / 8,
              1e-6);
}

TEST(SensorModelTest, BeamModelIntegratesToItsWeights) {
  // Each component is a density on [0, z_max] (p_max a point mass), so the
  // mixture integrates to z_hit + z_short + z_max + z_rand.
  SensorModelOptions o;
  for (double z_star : {0.5, 3.0, 7.9}) {
    const int n = 400000;
    const double h = 8.0 / n;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += BeamModelProbability((i + 0.5) * h, z_star, o, 8.0) * h;
    sum += o.z_max;  // the point mass at z = z_max
    EXPECT_NEAR(sum, o.z_hit + o.z_short + o.z_max + o.z_rand, 2e-4) << z_star;
  }
}

TEST(SensorModelTest, EvenBeamSubset) {
  EXPECT_EQ(EvenBeamSubset(10, 30), (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(EvenBeamSubset(360, 4), (std::vector<int>{0, 90, 180, 270}));
  EXPECT_EQ(EvenBeamSubset(181, 3), (std::vector<int>{0, 60, 120}));
  EXPECT_THROW(EvenBeamSubset(0, 3), InputError);
}

// A 2 m x 2 m grid at 0.1 m with one occupied cell, (12, 10) (centre
// (1.25, 1.05)), and a 4-beam laser: the endpoint distances are easy by hand.
class LikelihoodFieldTest : public ::testing::Test {
 protected:
  LikelihoodFieldTest() : grid_(20, 20, 0.1) {
    grid_.Set({12, 10}, CellState::kOccupied);
    laser_.fov = 2 * kPi;
    laser_.beams = 4;  // 0, 90, 180, 270 degrees
    laser_.max_range = 4.0;
  }
  OccupancyGrid grid_;
  LaserOptions laser_;
};

TEST_F(LikelihoodFieldTest, ScanLikelihoodIsTheProductOfTable63) {
  SensorModelOptions o;
  o.max_distance = 2.0;
  const LikelihoodField field(grid_, o, laser_.max_range);
  Laser laser(laser_);
  LaserScan scan = laser.MakeScan();
  // Beam angles are -180, -90, 0, 90 degrees. From (1.05, 1.05) facing +x:
  // beam 2 (0 deg) reads 0.2 m -> endpoint (1.25, 1.05), on the obstacle's
  // centre (d = 0); beam 3 (+90) reads 0.5 -> (1.05, 1.55), d = hypot(0.2,
  // 0.5); beam 0 reads max range (skipped); beam 1 (-90) reads 0.3 -> (1.05,
  // 0.75): d = hypot(0.2, 0.3).
  scan.ranges = {4.0f, 0.3f, 0.2f, 0.5f};
  PreparedScan prepared;
  PrepareScan(scan, laser_, EvenBeamSubset(4, 30), &prepared);
  ASSERT_EQ(prepared.end_x.size(), 3u);
  const double expected = std::log(LikelihoodFieldBeamProbability(0.0, o, 4.0)) +
                          std::log(LikelihoodFieldBeamProbability(std::hypot(0.2, 0.5), o, 4.0)) +
                          std::log(LikelihoodFieldBeamProbability(std::hypot(0.2, 0.3), o, 4.0));
  EXPECT_NEAR(field.ScanLogLikelihood({1.05, 1.05, 0.0}, prepared), expected, 1e-4);
  // Turned by 90 degrees: distances by brute force over the one occupied
  // cell, from the centre of the cell each endpoint falls in.
  const Pose2D turned{1.05, 1.05, kPi / 2};
  double brute = 0.0;
  for (size_t k = 0; k < prepared.end_x.size(); ++k) {
    const Eigen::Vector2d e = turned * Eigen::Vector2d(prepared.end_x[k], prepared.end_y[k]);
    const CellIndex c = grid_.WorldToCell(e);
    const double d = grid_.Contains(c)
                         ? std::min(2.0, (grid_.CellCenter(c) - Eigen::Vector2d(1.25, 1.05)).norm())
                         : 2.0;
    brute += std::log(LikelihoodFieldBeamProbability(d, o, 4.0));
  }
  EXPECT_NEAR(field.ScanLogLikelihood(turned, prepared), brute, 1e-4);
}

TEST_F(LikelihoodFieldTest, BeamSkipDropsTheBeamsThatFitTooFewPoses) {
  SensorModelOptions o;
  o.beam_skip = true;
  const LikelihoodField field(grid_, o, laser_.max_range);
  LaserScan scan = Laser(laser_).MakeScan();
  // As above from (1.05, 1.05, 0): endpoints at 0 m and hypot(0.2, 0.3) =
  // 0.36 m from the obstacle fit (< beam_skip_distance 0.5 m); the one at
  // hypot(0.2, 0.5) = 0.54 m fits no pose, so it is dropped.
  scan.ranges = {4.0f, 0.3f, 0.2f, 0.5f};
  PreparedScan prepared;
  PrepareScan(scan, laser_, EvenBeamSubset(4, 30), &prepared);
  ASSERT_EQ(prepared.end_x.size(), 3u);
  const Pose2D g = field.ToGridFrame({1.05, 1.05, 0.0});
  const float x = static_cast<float>(g.x), y = static_cast<float>(g.y);
  const float c = static_cast<float>(std::cos(g.theta)), s = static_cast<float>(std::sin(g.theta));
  std::vector<float> scratch;
  double skipped = 0.0;
  field.ScanLogLikelihoodGridBeamSkip(&x, &y, &c, &s, 1, prepared, &scratch, &skipped);
  const double expected = std::log(LikelihoodFieldBeamProbability(0.0, o, 4.0)) +
                          std::log(LikelihoodFieldBeamProbability(std::hypot(0.2, 0.3), o, 4.0));
  EXPECT_NEAR(skipped, expected, 1e-4);
  // Dropping one beam of three is more than an error threshold of 0.2
  // allows: the filter counts as lost and every beam is used.
  o.beam_skip_error_threshold = 0.2;
  const LikelihoodField lost(grid_, o, laser_.max_range);
  double all = 0.0;
  lost.ScanLogLikelihoodGridBeamSkip(&x, &y, &c, &s, 1, prepared, &scratch, &all);
  EXPECT_NEAR(all, lost.ScanLogLikelihood({1.05, 1.05, 0.0}, prepared), 1e-6);
  EXPECT_LT(all, skipped);
}

// Many poses at once (vectorised in blocks) give each pose's one-at-a-time
// sum bit for bit, for poses on and off the map (ranges up to 3 m on a 2 m map) and a count that is
// not a multiple of the block.
TEST_F(LikelihoodFieldTest, ManyPosesMatchOnePoseAtATimeExactly) {
  SensorModelOptions o;
  o.max_distance = 2.0;
  const LikelihoodField field(grid_, o, laser_.max_range);
  LaserOptions lo = laser_;
  lo.beams = 37;
  Laser laser(lo);
  LaserScan scan = laser.MakeScan();
  Rng rng(7);
  for (float& r : scan.ranges) r = static_cast<float>(Uniform(rng, 0.05, 3.0));
  PreparedScan prepared;
  PrepareScan(scan, lo, EvenBeamSubset(37, 37), &prepared);
  const size_t n = 53;
  std::vector<float> gx(n), gy(n), gc(n), gs(n);
  for (size_t i = 0; i < n; ++i) {
    const Pose2D g = field.ToGridFrame(
        {Uniform(rng, -0.5, 2.5), Uniform(rng, -0.5, 2.5), Uniform(rng, -kPi, kPi)});
    gx[i] = static_cast<float>(g.x);
    gy[i] = static_cast<float>(g.y);
    gc[i] = static_cast<float>(std::cos(g.theta));
    gs[i] = static_cast<float>(std::sin(g.theta));
  }
  std::vector<double> all(n);
  field.ScanLogLikelihoodGrid(gx.data(), gy.data(), gc.data(), gs.data(), n, prepared, all.data());
  for (size_t i = 0; i < n; ++i) {
    double one = 0.0;
    field.ScanLogLikelihoodGrid(&gx[i], &gy[i], &gc[i], &gs[i], 1, prepared, &one);
    EXPECT_EQ(all[i], one) << "pose " << i;
  }
}

TEST_F(LikelihoodFieldTest, EndpointsOffTheMapCountAsFarFromObstacles) {
  SensorModelOptions o;
  const LikelihoodField field(grid_, o, laser_.max_range);
  EXPECT_NEAR(field.PointLogLikelihood({-5.0, 1.0}),
              std::log(LikelihoodFieldBeamProbability(o.max_distance, o, 4.0)), 1e-6);
  EXPECT_NEAR(field.PointLogLikelihood({1.25, 1.05}),
              std::log(LikelihoodFieldBeamProbability(0.0, o, 4.0)), 1e-6);
}

TEST(LikelihoodFieldUnknownTest, UnknownCellsAreWallsUnlessAsked) {
  // 4 x 2 m of free cells at 0.1 m whose right half is unknown and has no
  // occupied cell: the simulator's rays stop at x = 2 m, so the default
  // field puts an obstacle there; AMCL's (occupied only) has none at all.
  OccupancyGrid g(40, 20, 0.1);
  for (int y = 0; y < 20; ++y)
    for (int x = 20; x < 40; ++x) g.Set({x, y}, CellState::kUnknown);
  SensorModelOptions o;
  ASSERT_TRUE(o.unknown_is_occupied);
  const LikelihoodField walls(g, o, 8.0);
  EXPECT_NEAR(walls.PointLogLikelihood({2.05, 1.0}),
              std::log(LikelihoodFieldBeamProbability(0.0, o, 8.0)), 1e-6);
  EXPECT_NEAR(walls.PointLogLikelihood({1.55, 1.0}),
              std::log(LikelihoodFieldBeamProbability(0.5, o, 8.0)), 1e-5);
  o.unknown_is_occupied = false;
  const LikelihoodField amcl(g, o, 8.0);
  EXPECT_NEAR(amcl.PointLogLikelihood({2.05, 1.0}),
              std::log(LikelihoodFieldBeamProbability(o.max_distance, o, 8.0)), 1e-6);
}

TEST_F(LikelihoodFieldTest, PrecomputedDistanceMapMustMatchTheGrid) {
  SensorModelOptions o;
  const OccupancyGrid coarse(10, 10, 0.2);
  auto wrong_resolution = std::make_shared<const DistanceMap>(coarse, o.max_distance);
  try {
    LikelihoodField field(grid_, wrong_resolution, o, 4.0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'resolution'"));
  }
  auto wrong_cap = std::make_shared<const DistanceMap>(grid_, 1.0);
  EXPECT_THROW(LikelihoodField(grid_, wrong_cap, o, 4.0), InputError);
  auto right = std::make_shared<const DistanceMap>(grid_, o.max_distance);
  EXPECT_NO_THROW(LikelihoodField(grid_, right, o, 4.0));
  // The same check through MCL.
  MclOptions mo;
  EXPECT_THROW(MclLocalizer(grid_, laser_, mo, wrong_resolution), InputError);
}

TEST_F(LikelihoodFieldTest, BeamModelScanUsesExactRayCasts) {
  SensorModelOptions o;
  o.type = SensorModelType::kBeam;
  const RayCaster caster(grid_);
  Laser laser(laser_);
  LaserScan scan = laser.MakeScan();
  // From (0.55, 1.05) facing +x the 0-degree beam hits the obstacle's left
  // face at x = 1.2: z* = 0.65. The others leave the 2 m grid: z* = max.
  scan.ranges = {4.0f, 4.0f, 0.6f, 4.0f};
  PreparedScan prepared;
  PrepareScan(scan, laser_, EvenBeamSubset(4, 30), &prepared);
  const double expected = 3 * std::log(BeamModelProbability(4.0, 4.0, o, 4.0)) +
                          std::log(BeamModelProbability(0.6f, 0.65, o, 4.0));
  EXPECT_NEAR(BeamModelScanLogLikelihood(caster, {0.55, 1.05, 0.0}, prepared, o), expected, 1e-5);
}

TEST(SensorModelOptionsTest, ValidateNamesTheKey) {
  SensorModelOptions o;
  o.sigma_hit = 0.0;
  try {
    o.Validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'sigma_hit'"));
  }
  o = {};
  o.exponent = 1.5;
  EXPECT_THROW(o.Validate(), InputError);
  o = {};
  o.beam_skip_threshold = 1.5;
  EXPECT_THROW(o.Validate(), InputError);
}

}  // namespace
}  // namespace annloc
