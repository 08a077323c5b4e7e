#include "annloc/learned/occlusion_augment.h"

#include <cmath>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/learned/scan_net.h"
#include "annloc/sim/test_worlds.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

// 'count' noisy 360-beam scans at the centre of an empty 10 x 8 m arena,
// headings spread over the circle.
Dataset CentreScans(int count) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, /*items=*/false, /*rooms=*/false, 0.05);
  const Eigen::Vector2d c = 0.5 * (spec.world.grid.MinCorner() + spec.world.grid.MaxCorner());
  std::vector<Pose2D> poses;
  for (int i = 0; i < count; ++i) poses.push_back({c.x(), c.y(), 2 * kPi * i / count - kPi});
  return ScanPoses(spec, poses, true, 5);
}

bool SameRanges(const Dataset& a, const Dataset& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a.samples[i].ranges != b.samples[i].ranges) return false;
  }
  return true;
}

// The same seed gives the same scans, another seed others; probability 0
// leaves them bit for bit.
TEST(OcclusionAugmentTest, SameSeedSameScansOtherSeedOtherScans) {
  const Dataset clean = CentreScans(40);
  Dataset a = clean, b = clean, c = clean, d = clean;
  OcclusionAugmentOptions o;
  o.probability = 0.5;
  const int na = AugmentOcclusions(a, o, 0.03, 11);
  EXPECT_EQ(AugmentOcclusions(b, o, 0.03, 11), na);
  EXPECT_TRUE(SameRanges(a, b));
  AugmentOcclusions(c, o, 0.03, 12);
  EXPECT_FALSE(SameRanges(a, c));
  EXPECT_FALSE(SameRanges(a, clean));
  o.probability = 0.0;
  EXPECT_EQ(AugmentOcclusions(d, o, 0.03, 11), 0);
  EXPECT_TRUE(SameRanges(d, clean));
}

// One disc of radius 0.5 m centred 2 m from the laser, walls >= 4 m away:
// noise-free, the occluded beams read the disc's near side, between
// 2 - 0.5 = 1.5 m (the beam through its centre) and the tangent length
// sqrt(2^2 - 0.5^2) = 1.94 m, and they are one run of about
// 2 asin(0.5 / 2) / 1 deg = 29 beams; the others keep their readings.
TEST(OcclusionAugmentTest, AnOccludedScanReadsTheDiscAsARunOfShortBeams) {
  const Dataset clean = CentreScans(30);
  Dataset d = clean;
  OcclusionAugmentOptions o;
  o.probability = 1.0;
  o.discs.max_discs = 1;
  o.discs.min_distance = o.discs.max_distance = 2.0;
  o.discs.min_radius = o.discs.max_radius = 0.5;
  ASSERT_EQ(AugmentOcclusions(d, o, 0.0, 7), 30);
  for (size_t i = 0; i < d.size(); ++i) {
    const std::vector<float>& before = clean.samples[i].ranges;
    const std::vector<float>& after = d.samples[i].ranges;
    int changed = 0, runs = 0;
    double nearest = 1e9;
    for (size_t k = 0; k < after.size(); ++k) {
      const bool ch = after[k] != before[k];
      if (!ch) continue;
      ++changed;
      const size_t prev = (k + after.size() - 1) % after.size();
      if (after[prev] == before[prev]) ++runs;
      EXPECT_LT(after[k], before[k]);
      EXPECT_GE(after[k], 1.5 - 1e-6);
      EXPECT_LE(after[k], std::sqrt(2.0 * 2.0 - 0.25) + 1e-6);
      nearest = std::min(nearest, static_cast<double>(after[k]));
    }
    EXPECT_NEAR(changed, 29, 1) << "scan " << i;
    EXPECT_EQ(runs, 1) << "scan " << i;
    EXPECT_NEAR(nearest, 1.5, 0.005) << "scan " << i;  // a beam within 0.5 deg of the centre
  }
}

// Of 400 scans at probability 0.5 the occluded count is Binomial(400, 0.5):
// mean 200, sd 10; [150, 250] is 5 sd, a false alarm below 1e-6.
TEST(OcclusionAugmentTest, OccludesTheStatedShareOfScans) {
  Dataset d = CentreScans(400);
  OcclusionAugmentOptions o;
  o.probability = 0.5;
  const int n = AugmentOcclusions(d, o, 0.03, 21);
  EXPECT_GE(n, 150);
  EXPECT_LE(n, 250);
}

TEST(OcclusionAugmentTest, ValidateNamesTheField) {
  OcclusionAugmentOptions o;
  o.probability = 1.5;
  EXPECT_THROW(o.Validate(), InputError);
  o.probability = 0.5;
  o.discs.max_discs = 0;
  try {
    o.Validate();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_discs"), std::string::npos) << e.what();
  }
  o.probability = 0.0;
  EXPECT_NO_THROW(o.Validate());
}

}  // namespace
}  // namespace annloc
