#include "annloc/learned/scan_sets.h"

#include <set>
#include <vector>

#include "annloc/sim/test_worlds.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

// The spacing grows until the lattice fits max_points points of
// 'headings' scans each; a lattice that fits keeps its spacing.
TEST(ScanSetsTest, LatticeGrowsItsSpacingToFitMaxPoints) {
  const WorldSpec spec = sim_testing::MakeArena(6.0, 4.0, /*items=*/false, /*rooms=*/false, 0.05);
  LatticeOptions o;
  o.spacing_m = 0.2;
  o.headings = 2;
  o.max_points = 50;
  double used = 0.0;
  const Dataset d = CollectLattice(spec, o, 3, &used);
  EXPECT_GT(used, o.spacing_m);
  EXPECT_LE(d.size(), static_cast<size_t>(o.max_points * o.headings));
  EXPECT_GT(d.size(), 0u);
  o.max_points = 100000;
  CollectLattice(spec, o, 3, &used);
  EXPECT_EQ(used, o.spacing_m);
}

TEST(ScanSetsTest, TestPosesAreDistinctAndCounted) {
  const WorldSpec spec = sim_testing::MakeArena(6.0, 4.0, /*items=*/false, /*rooms=*/false, 0.05);
  const Dataset d = CollectTestPoses(spec, 40, 0.1, 9);
  ASSERT_EQ(d.size(), 40u);
  std::set<std::pair<double, double>> seen;
  for (const Sample& s : d.samples) seen.insert({s.pose.x, s.pose.y});
  EXPECT_EQ(seen.size(), 40u);
}

// Every kept step of a drive carries a full scan, in time order.
TEST(ScanSetsTest, DriveScansKeepsTheStepsWithAScan) {
  const WorldSpec spec = sim_testing::MakeArena(6.0, 4.0, /*items=*/false, /*rooms=*/false, 0.05);
  const std::vector<ScanStep> steps = DriveScans(spec, "loop", 5.0, 2);
  ASSERT_GT(steps.size(), 5u);
  for (size_t i = 0; i < steps.size(); ++i) {
    EXPECT_EQ(steps[i].ranges.size(), static_cast<size_t>(spec.laser.beams));
    if (i > 0) {
      EXPECT_GT(steps[i].time, steps[i - 1].time);
    }
  }
}

}  // namespace
}  // namespace annloc
