#include "annloc/learned/building.h"

#include <cmath>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "annloc/learned/learned_test_helpers.h"
#include "annloc/sensor/laser.h"
#include "annloc/sensor/ray_caster.h"
#include "annloc/sim/test_worlds.h"
#include "annloc/world/distance_map.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

// Every drawn pose lies in a free cell with the asked clearance.
TEST(BuildingTest, FreePosesKeepTheirClearance) {
  const WorldSpec spec = sim_testing::MakeArena(6.0, 4.0, /*items=*/true, /*rooms=*/false, 0.05);
  const OccupancyGrid& grid = spec.world.grid;
  const std::vector<CellIndex> cells = FreeCells(grid, 0.3);
  ASSERT_FALSE(cells.empty());
  const DistanceMap dist(grid, 1.0, true);
  Rng rng(4);
  std::vector<Pose2D> poses;
  SampleFreePoses(grid, cells, 500, rng, poses);
  ASSERT_EQ(poses.size(), 500u);
  for (const Pose2D& p : poses) {
    const CellIndex c = grid.WorldToCell(p.translation());
    ASSERT_EQ(grid.state(c), CellState::kFree);
    // The cell's centre is 0.3 m clear; the pose is within half a cell of it.
    EXPECT_GE(dist.At(c), 0.3);
    EXPECT_GE(p.theta, -kPi);
    EXPECT_LT(p.theta, kPi);
  }
  EXPECT_THROW(SampleFreePoses(grid, {}, 1, rng, poses), InputError);
}

// The map's own check: 1 at the pose a noise-free scan was taken from,
// less a metre away.
TEST(BuildingTest, MapCheckExplainsTheScanAtItsPose) {
  const WorldSpec spec = sim_testing::MakeArena(6.0, 4.0, true, false, 0.05);
  LaserOptions lo = spec.laser;
  lo.range_noise_stddev = 0.0;
  lo.dropout_probability = 0.0;
  const RayCaster caster(spec.world.grid);
  const Laser laser(lo);
  const Pose2D pose{2.0, 1.5, 0.3};
  const LaserScan scan = laser.Scan(caster, pose, nullptr);
  const CandidateCheck check = MapCheck(caster, lo, 0.05, 2, lo.max_range);
  EXPECT_DOUBLE_EQ(check(pose, scan.ranges), 1.0);
  EXPECT_LT(check(Pose2D{3.0, 1.5, 0.3}, scan.ranges), 0.9);
}

// A skipped scan restarts the vote; dt comes from the stamps and a stamp
// back in time is counted (and read as dt 0).
TEST(BuildingTest, RunSequenceVoteSkipsAndCountsTimeReversals) {
  const TinyEnsemble tiny = MakeTinyEnsemble(5);
  SequenceVoteOptions o;
  std::vector<SequenceScan> scans;
  for (size_t i = 0; i < 6; ++i) {
    scans.push_back({tiny.train.samples[i].ranges, static_cast<double>(i), i != 2});
  }
  scans[4].time_s = 2.5;  // before scan 3's stamp
  SequenceVote vote(tiny.members, o);
  const SequenceVoteTrace t = RunSequenceVote(vote, scans);
  ASSERT_EQ(t.answers.size(), 6u);
  EXPECT_FALSE(t.answers[2].has_value());
  EXPECT_EQ(t.update_us.size(), 5u);
  EXPECT_EQ(t.time_reversals, 1);
  // After the skipped scan the vote starts afresh: scan 3 gets the answer a
  // fresh vote gives it.
  SequenceVote fresh(tiny.members, o);
  EXPECT_EQ(fresh.Update(scans[3].ranges, 0.0).pose.x, t.answers[3]->x);
}

// Members are the networks Train gives for their derived seeds, whatever
// the threads.
TEST(BuildingTest, TrainEnsembleMembersFollowTheirSeeds) {
  const TinyEnsemble tiny = MakeTinyEnsemble(1);
  ResponsibleNetsOptions o;
  o.split.regions = 3;
  o.region_net.hidden = {6};
  o.region_net.trainer.max_epochs = 5;
  o.classifier.hidden = {6};
  o.classifier.trainer.max_epochs = 5;
  o.seed = 9;
  const std::vector<ResponsibleNets> members = TrainEnsemble(tiny.train, o, 2, 4, 100, 2);
  ASSERT_EQ(members.size(), 2u);
  for (int m = 0; m < 2; ++m) {
    ResponsibleNetsOptions mo = o;
    mo.split.regions = 4;
    mo.seed = DeriveSeed(o.seed, 100 + static_cast<uint64_t>(m));
    const ResponsibleNets alone = ResponsibleNets::Train(tiny.train, mo);
    EXPECT_EQ(members[m].regions(), 4);
    for (size_t i = 0; i < tiny.train.size(); i += 5) {
      const Pose2D a = members[m].Estimate(tiny.train.samples[i].ranges).pose;
      const Pose2D b = alone.Estimate(tiny.train.samples[i].ranges).pose;
      EXPECT_EQ(a.x, b.x);
      EXPECT_EQ(a.y, b.y);
    }
  }
}

}  // namespace
}  // namespace annloc
