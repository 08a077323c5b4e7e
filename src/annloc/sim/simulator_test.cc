#include "annloc/sim/simulator.h"

#include "annloc/common/error.h"
#include "annloc/sim/test_worlds.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

TEST(SimulatorTest, SameSeedSameRunDifferentSeedDifferentRun) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, true, false);
  const SimRun a = Drive(spec, "loop", 30.0, 42);
  const SimRun b = Drive(spec, "loop", 30.0, 42);
  const SimRun c = Drive(spec, "loop", 30.0, 43);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  ASSERT_EQ(a.steps.size(), 301u);  // t = 0, 0.1, ..., 30 s
  for (size_t i = 0; i < a.steps.size(); ++i) {
    ASSERT_EQ(a.steps[i].odom_pose.x, b.steps[i].odom_pose.x);
    ASSERT_EQ(a.steps[i].ranges, b.steps[i].ranges);
    ASSERT_EQ(a.steps[i].command, b.steps[i].command);
  }
  EXPECT_NE(a.steps.back().odom_pose.x, c.steps.back().odom_pose.x);
  EXPECT_EQ(a.seed, 42u);
  EXPECT_EQ(a.path, "loop");
  EXPECT_EQ(a.world_source, "test-arena");
}

TEST(SimulatorTest, StepRecordsAreConsistent) {
  WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, true, false);
  spec.laser.range_noise_stddev = 0;
  const SimRun run = Drive(spec, "line", 20.0, 7);
  const double dt = spec.robot.dt;
  for (size_t i = 0; i < run.steps.size(); ++i) {
    const RunStep& s = run.steps[i];
    EXPECT_NEAR(s.time, i * dt, 1e-9);
    EXPECT_EQ(s.ranges.size(), static_cast<size_t>(spec.laser.beams));
    if (i + 1 < run.steps.size() && !s.collided) {
      // The next true pose is the exact arc of this step's command.
      const Pose2D next = IntegrateUnicycle(s.true_pose, s.command, dt);
      EXPECT_NEAR(next.x, run.steps[i + 1].true_pose.x, 1e-9);
      EXPECT_NEAR(next.y, run.steps[i + 1].true_pose.y, 1e-9);
    }
  }
  // Odometry starts at the truth and drifts.
  EXPECT_EQ(run.steps.front().odom_pose.x, run.steps.front().true_pose.x);
  EXPECT_GT(Distance(run.steps.back().odom_pose, run.steps.back().true_pose), 0.0);
}

TEST(SimulatorTest, LaserNoiseDoesNotChangeTheTrajectory) {
  WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, true, false);
  SimulatorOptions quiet;
  quiet.laser_noise = false;
  const SimRun a = Drive(spec, "loop", 10.0, 3);
  const SimRun b = Drive(spec, "loop", 10.0, 3, {}, quiet);
  EXPECT_EQ(a.steps.back().odom_pose.x, b.steps.back().odom_pose.x);
  EXPECT_NE(a.steps.back().ranges, b.steps.back().ranges);
}

TEST(SimulatorTest, StallingIsReportedAndEndsTheRun) {
  const WorldSpec spec = sim_testing::MakeArena();
  SimulatorOptions o;
  o.max_consecutive_stalls = 5;
  const Simulator sim(spec, o);
  // A waypoint beyond the wall: the follower pushes into it.
  WaypointFollower f({{{12.0, 4.0}, 0.0}});
  const SimRun run = sim.Drive(f, {9.0, 4.0, 0.0}, 60.0, 1);
  EXPECT_EQ(run.collisions, 5);
  EXPECT_FALSE(run.completed);
  EXPECT_TRUE(run.steps.back().collided);
  EXPECT_LT(run.steps.size(), 100u);
}

TEST(SimulatorTest, BadArgumentsAreInputErrors) {
  const WorldSpec spec = sim_testing::MakeArena();
  EXPECT_THROW(Drive(spec, "loop", 0.0, 1), InputError);
  EXPECT_THROW(Drive(spec, "nope", 10.0, 1), InputError);
  SimulatorOptions o;
  o.scan_every = 0;
  EXPECT_THROW(Simulator(spec, o), InputError);
}

}  // namespace
}  // namespace annloc
