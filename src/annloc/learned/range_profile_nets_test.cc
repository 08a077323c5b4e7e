#include "annloc/learned/range_profile_nets.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "annloc/learned/learned_test_helpers.h"
#include "annloc/sensor/laser.h"
#include "annloc/sensor/ray_caster.h"
#include "annloc/sim/test_worlds.h"

namespace annloc {
namespace {

constexpr int kBearings = 36;
constexpr double kMaxRange = 12.0;

// Ray-cast profiles at 'count' uniform positions with 0.4 m clearance in
// the 10 x 8 m arena with its two items.
struct Samples {
  std::vector<Eigen::Vector2d> positions;
  std::vector<std::vector<float>> profiles;
};
Samples CastSamples(const RayCaster& caster, int count, uint64_t seed) {
  Samples s;
  Rng rng(seed);
  while (static_cast<int>(s.positions.size()) < count) {
    const Eigen::Vector2d p(Uniform(rng, 0.4, 9.6), Uniform(rng, 0.4, 7.6));
    if ((p - Eigen::Vector2d(2.5, 2.5)).cwiseAbs().maxCoeff() < 0.9) continue;  // the box
    if ((p - Eigen::Vector2d(7.0, 5.5)).norm() < 0.9) continue;                 // the disc
    std::vector<float> pr(kBearings);
    for (int j = 0; j < kBearings; ++j) {
      pr[j] = static_cast<float>(caster.Cast(p, 2 * kPi * j / kBearings, kMaxRange));
    }
    s.positions.push_back(p);
    s.profiles.push_back(std::move(pr));
  }
  return s;
}

RangeProfileNetsOptions SmallOptions() {
  RangeProfileNetsOptions o;
  o.split.regions = 6;
  o.bearings = kBearings;
  o.max_range = kMaxRange;
  o.net.hidden = {32, 32};
  o.net.trainer.max_epochs = 150;
  o.seed = 3;
  o.threads = 2;
  return o;
}

class RangeProfileNetsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    spec_ = new WorldSpec(sim_testing::MakeArena(10.0, 8.0, /*items=*/true));
    caster_ = new RayCaster(spec_->world.grid);
    const Samples train = CastSamples(*caster_, 3000, 11);
    nets_ = new RangeProfileNets(
        RangeProfileNets::Train(train.positions, train.profiles, SmallOptions()));
  }
  static void TearDownTestSuite() {
    delete nets_;
    delete caster_;
    delete spec_;
  }
  static WorldSpec* spec_;
  static RayCaster* caster_;
  static RangeProfileNets* nets_;
};
WorldSpec* RangeProfileNetsTest::spec_ = nullptr;
RayCaster* RangeProfileNetsTest::caster_ = nullptr;
RangeProfileNets* RangeProfileNetsTest::nets_ = nullptr;

// At positions it never trained on, the networks' profile follows the ray
// casts: median absolute error a fraction of the arena's 10 m.
TEST_F(RangeProfileNetsTest, PredictsTheRayCastProfileAtUnseenPositions) {
  const Samples test = CastSamples(*caster_, 200, 12);
  std::vector<double> err;
  std::vector<float> out(kBearings);
  for (size_t i = 0; i < test.positions.size(); ++i) {
    nets_->Profile(test.positions[i], out);
    for (int j = 0; j < kBearings; ++j) err.push_back(std::abs(out[j] - test.profiles[i][j]));
  }
  std::sort(err.begin(), err.end());
  const double median = err[err.size() / 2];
  // A constant guess (every range 4 m) is off by about 1.5 m here.
  EXPECT_LT(median, 0.25) << "median |error| " << median << " m";
  EXPECT_EQ(nets_->bearings(), kBearings);
  EXPECT_EQ(nets_->split().size(), 6);
}

// A noisy scan checks high at its own pose and low half a metre or 20
// degrees away: the check tells the pose that explains the scan.
TEST_F(RangeProfileNetsTest, CheckIsHighAtTheTruePoseAndLowAway) {
  LaserOptions lo;
  lo.fov = kPi;
  lo.beams = 181;
  lo.max_range = kMaxRange;
  lo.range_noise_stddev = 0.02;
  const Laser laser(lo);
  Rng rng(5);
  double at_truth = 0, shifted = 0, turned = 0;
  const std::vector<Pose2D> poses = {
      {5.0, 2.0, 0.3}, {4.0, 6.0, -2.0}, {8.5, 2.0, 1.6}, {1.5, 5.0, 3.0}, {6.0, 4.0, -0.7}};
  for (const Pose2D& p : poses) {
    const LaserScan scan = laser.Scan(*caster_, p, &rng);
    at_truth += nets_->Check(p, scan.ranges, lo, 0.3) / poses.size();
    shifted += nets_->Check({p.x + 0.5, p.y, p.theta}, scan.ranges, lo, 0.3) / poses.size();
    turned += nets_->Check({p.x, p.y, p.theta + DegToRad(20)}, scan.ranges, lo, 0.3) / poses.size();
  }
  EXPECT_GT(at_truth, 0.7);
  EXPECT_LT(shifted, at_truth - 0.25);
  EXPECT_LT(turned, at_truth - 0.25);
  // No returns: 0. A stride reads every stride-th beam only.
  EXPECT_EQ(nets_->Check(poses[0], std::vector<float>(181, kMaxRange), lo, 0.3), 0.0);
  const LaserScan scan = laser.Scan(*caster_, poses[0], nullptr);
  EXPECT_GT(nets_->Check(poses[0], scan.ranges, lo, 0.3, 4), 0.6);
  // A scan that does not fit the laser, or no stride, is an error.
  EXPECT_THROW(nets_->Check(poses[0], std::vector<float>(180, 3.0f), lo, 0.3), InputError);
  EXPECT_THROW(nets_->Check(poses[0], scan.ranges, lo, 0.3, 0), InputError);
}

// A beam is explained when its range lies within the tolerance of the band
// between the ranges predicted at the two profile bearings around it, so a
// beam halfway between two bearings across a depth edge is explained by
// either side (a linear interpolation would match neither), and one below
// the band is not.
TEST_F(RangeProfileNetsTest, CheckReadsTheBandBetweenTheTwoNearestBearings) {
  // 18 beams at -85, -75, ..., 85 degrees: each halfway between two of the
  // profile's 36 bearings (10 degrees apart) at heading 0.
  LaserOptions lo;
  lo.fov = DegToRad(170);
  lo.beams = 18;
  lo.max_range = kMaxRange;
  const Pose2D pose{4.0, 6.0, 0.0};
  std::vector<float> profile(kBearings);
  nets_->Profile(pose.translation(), profile);
  std::vector<float> far_side(lo.beams), near_side(lo.beams), below(lo.beams), above(lo.beams);
  int edges = 0;
  for (int i = 0; i < lo.beams; ++i) {
    const double bearing = std::fmod(lo.BeamAngle(i) + 2 * kPi, 2 * kPi);
    const int j0 = static_cast<int>(std::floor(bearing / (2 * kPi / kBearings)));
    const float a = profile[j0], b = profile[(j0 + 1) % kBearings];
    far_side[i] = std::max(a, b);
    near_side[i] = std::min(a, b);
    below[i] = std::max(0.0f, std::min(a, b) - 0.35f);
    above[i] = std::max(a, b) + 0.35f;  // a no return at or beyond kMaxRange
    // Here the interpolation ((a + b) / 2) is more than 0.3 m from both.
    edges += std::abs(a - b) > 0.6f ? 1 : 0;
  }
  ASSERT_GT(edges, 0) << "no depth edge among the beams: pick another pose";
  EXPECT_EQ(nets_->Check(pose, far_side, lo, 0.3), 1.0);
  EXPECT_EQ(nets_->Check(pose, near_side, lo, 0.3), 1.0);
  EXPECT_EQ(nets_->Check(pose, below, lo, 0.3), 0.0);
  EXPECT_EQ(nets_->Check(pose, above, lo, 0.3), 0.0);
}

TEST(RangeProfileNetsOptionsTest, BadInputNamesTheField) {
  for (const auto& [field, mutate] :
       std::vector<std::pair<std::string, void (*)(RangeProfileNetsOptions&)>>{
           {"profile.bearings", [](RangeProfileNetsOptions& o) { o.bearings = 3; }},
           {"profile.max_range", [](RangeProfileNetsOptions& o) { o.max_range = 0; }},
           {"profile.threads", [](RangeProfileNetsOptions& o) { o.threads = 0; }}}) {
    RangeProfileNetsOptions o = SmallOptions();
    mutate(o);
    try {
      o.Validate();
      ADD_FAILURE() << field << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
  const std::vector<Eigen::Vector2d> one = {{1.0, 1.0}};
  EXPECT_THROW(RangeProfileNets::Train(one, {std::vector<float>(5, 1.0f)}, SmallOptions()),
               InputError);
  EXPECT_THROW(RangeProfileNets::Train({}, {}, SmallOptions()), InputError);
}

// Same seed, same networks.
TEST(RangeProfileNetsDeterminismTest, SameSeedSameProfile) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, true);
  const RayCaster caster(spec.world.grid);
  const Samples s = CastSamples(caster, 300, 21);
  RangeProfileNetsOptions o = SmallOptions();
  o.split.regions = 2;
  o.net.trainer.max_epochs = 5;
  const RangeProfileNets a = RangeProfileNets::Train(s.positions, s.profiles, o);
  o.threads = 1;
  const RangeProfileNets b = RangeProfileNets::Train(s.positions, s.profiles, o);
  std::vector<float> pa(kBearings), pb(kBearings);
  a.Profile({3.0, 6.0}, pa);
  b.Profile({3.0, 6.0}, pb);
  EXPECT_EQ(pa, pb);
}

}  // namespace
}  // namespace annloc
