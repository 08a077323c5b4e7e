#include "annloc/sim/controller.h"

#include <cmath>

#include "annloc/common/error.h"
#include "annloc/sim/paths.h"
#include "annloc/sim/simulator.h"
#include "annloc/sim/test_worlds.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

WorldSpec NoiseFreeArena(bool items, bool rooms) {
  WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, items, rooms);
  spec.robot.odometry_noise = OdometryNoise::None();
  spec.laser.range_noise_stddev = 0.0;
  return spec;
}

TEST(WaypointFollowerTest, TurnsInPlaceWhenTheGoalIsBehind) {
  WaypointFollower f({{{-1.0, 0.0}, 0.0}});
  ControllerInput in;
  in.pose = {0, 0, 0};
  const VelocityCommand c = f.Update(in);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_NE(c.omega, 0.0);
  // Facing the goal it drives straight.
  in.pose = {0, 0, kPi};
  const VelocityCommand d = f.Update(in);
  EXPECT_GT(d.v, 0.0);
  EXPECT_NEAR(d.omega, 0.0, 1e-9);
  // Reaching it finishes the list.
  in.pose = {-1.0, 0.01, kPi};
  EXPECT_EQ(f.Update(in), VelocityCommand{});
  EXPECT_TRUE(f.done());
}

TEST(WaypointFollowerTest, VisitsWaypointsAndSpins) {
  const WorldSpec spec = NoiseFreeArena(false, false);
  const Simulator sim(spec);
  WaypointFollower f({{{3.0, 4.0}, 0.0}, {{3.0, 6.0}, 2 * kPi}, {{6.0, 6.0}, -kPi}});
  const SimRun run = sim.Drive(f, {2.0, 2.0, 0.0}, 120.0, 1);
  ASSERT_TRUE(run.completed);
  EXPECT_EQ(run.collisions, 0);
  const RunStep& last = run.steps.back();
  EXPECT_LT((last.true_pose.translation() - Eigen::Vector2d(6.0, 6.0)).norm(), 0.06);
  // Total spin: +2 pi at (3, 6) and -pi at (6, 6); the heading after the last
  // spin is the arrival heading (east, 0) minus pi.
  EXPECT_NEAR(std::abs(AngleDiff(last.true_pose.theta, kPi)), 0.0, 0.05);
  double ccw = 0;
  for (size_t i = 1; i < run.steps.size(); ++i) {
    const RunStep& s = run.steps[i - 1];
    if (s.command.v == 0.0 && s.command.omega > 0) {
      ccw += AngleDiff(run.steps[i].true_pose.theta, s.true_pose.theta);
    }
  }
  EXPECT_GT(ccw, 2 * kPi - 0.05);
}

TEST(WaypointFollowerTest, RejectsBadOptions) {
  WaypointFollowerOptions o;
  o.goal_tolerance = 0;
  EXPECT_THROW(WaypointFollower({}, o), InputError);
  EXPECT_THROW(WaypointFollower({{{NAN, 0.0}, 0.0}}), InputError);
}

TEST(SpiralControllerTest, ExpandsAndAvoidsObstacles) {
  const WorldSpec spec = NoiseFreeArena(true, false);
  const Simulator sim(spec);
  SpiralOptions o;
  SpiralController c(o);
  const SimRun run = sim.Drive(c, {5.0, 4.0, 0.0}, 180.0, 2);
  EXPECT_EQ(run.collisions, 0);
  EXPECT_GE(c.restarts(), 1);  // it met a wall and turned away
  // The curvature decreased before the first avoidance: radius grows.
  SpiralController fresh(o);
  ControllerInput in;
  double omega0 = 0, omega1 = 0;
  for (int i = 0; i < 200; ++i) {
    in.time = 0.1 * i;
    const VelocityCommand cmd = fresh.Update(in);
    if (i == 0) omega0 = cmd.omega;
    omega1 = cmd.omega;
    in.pose = IntegrateUnicycle(in.pose, cmd, 0.1);
  }
  EXPECT_NEAR(omega0, o.linear_speed / o.start_radius, 1e-12);
  EXPECT_LT(omega1, 0.5 * omega0);
  EXPECT_GT(fresh.radius(), 2 * o.start_radius);
  // The robot covers ground: it leaves a 1 m disc around the start.
  double far = 0;
  for (const RunStep& s : run.steps) {
    far = std::max(far, (s.true_pose.translation() - Eigen::Vector2d(5, 4)).norm());
  }
  EXPECT_GT(far, 2.0);
}

TEST(SpiralControllerTest, TurnsInPlaceWhenBlockedAhead) {
  SpiralController c;
  LaserScan scan;
  scan.angle_min = -kPi / 2;
  scan.angle_increment = kPi / 180;
  scan.max_range = 8;
  scan.ranges.assign(181, 8.0f);
  for (int i = 80; i <= 100; ++i) scan.ranges[i] = 0.3f;  // wall ahead
  for (int i = 0; i < 60; ++i) scan.ranges[i] = 0.5f;     // right side closed
  ControllerInput in;
  in.scan = &scan;
  const VelocityCommand cmd = c.Update(in);
  EXPECT_EQ(cmd.v, 0.0);
  EXPECT_GT(cmd.omega, 0.0);  // towards the open left side
  EXPECT_TRUE(c.avoiding());
}

class NamedPathTest : public ::testing::TestWithParam<std::tuple<std::string, bool>> {};

// Every named path, on the arena with items and on the two-room world: the
// layout keeps clear segments, and driving it finishes without a collision.
TEST_P(NamedPathTest, IsLaidOutClearAndDrivenWithoutCollision) {
  const auto& [name, rooms] = GetParam();
  const WorldSpec spec = NoiseFreeArena(!rooms, rooms);
  const Simulator sim(spec);
  PathOptions po;
  const PathPlan plan = PlanPath(name, sim.free_space(), spec.robot.radius, po);
  const double clearance = spec.robot.radius + po.margin;
  Eigen::Vector2d prev = plan.start.translation();
  for (const Waypoint& w : plan.waypoints) {
    EXPECT_TRUE(sim.free_space().SegmentIsClear(prev, w.position, clearance));
    prev = w.position;
  }
  if (name == "loop") {
    ASSERT_FALSE(plan.waypoints.empty());
    EXPECT_LT((plan.waypoints.back().position - plan.start.translation()).norm(), 1e-9);
  }
  std::unique_ptr<Controller> c = MakePathController(plan, po);
  const SimRun run = sim.Drive(*c, plan.start, name == "spiral" ? 120.0 : 900.0, 5);
  EXPECT_EQ(run.collisions, 0) << name;
  if (name != "spiral") {
    EXPECT_TRUE(run.completed) << name;
  }
  if (name == "rotate") {
    EXPECT_LT(Distance(run.steps.back().true_pose, plan.start), 1e-9);
  } else {
    double far = 0;
    for (const RunStep& s : run.steps) far = std::max(far, Distance(s.true_pose, plan.start));
    EXPECT_GT(far, 2.0) << name;
  }
}

INSTANTIATE_TEST_SUITE_P(AllPaths, NamedPathTest,
                         ::testing::Combine(::testing::Values("rotate", "line", "loop", "lawnmower",
                                                              "spiral"),
                                            ::testing::Bool()),
                         [](const auto& param_info) {
                           return std::get<0>(param_info.param) +
                                  (std::get<1>(param_info.param) ? "_rooms" : "_items");
                         });

TEST(PathsTest, LoopInTwoRoomsGoesThroughTheDoor) {
  const WorldSpec spec = NoiseFreeArena(false, true);
  const FreeSpace fs(spec.world.grid);
  const PathPlan plan = PlanPath("loop", fs, spec.robot.radius);
  bool west = false, east = false;
  for (const Waypoint& w : plan.waypoints) {
    west |= w.position.x() < 4.5;
    east |= w.position.x() > 5.5;
  }
  EXPECT_TRUE(west && east);
}

TEST(PathsTest, UnknownNameAndNoRoomAreInputErrors) {
  const WorldSpec spec = NoiseFreeArena(false, false);
  const FreeSpace fs(spec.world.grid);
  EXPECT_THROW(PlanPath("zigzag", fs, 0.2), InputError);
  EXPECT_THROW(PlanPath("loop", fs, 20.0), InputError);
}

}  // namespace
}  // namespace annloc
