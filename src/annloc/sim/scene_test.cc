#include "annloc/sim/scene.h"

#include "annloc/common/error.h"
#include "annloc/sim/test_worlds.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

SceneRobot Robot(const WorldSpec& spec, const std::string& name, const Pose2D& start) {
  SceneRobot r;
  r.name = name;
  r.robot = spec.robot;
  r.laser = spec.laser;
  r.start = start;
  return r;
}

TEST(SceneTest, ARobotFollowsItsPathAndTheOtherRotatesInPlace) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0);
  SceneRobot a = Robot(spec, "a", Pose2D(2, 2, 0));
  a.path = {{6, 2}};
  SceneRobot b = Robot(spec, "b", Pose2D(5, 6, 0));
  b.pattern = "rotate";
  b.turns = 1;
  const MultiRun run = DriveScene(spec, {a, b}, {}, 30.0, 3);
  ASSERT_EQ(run.robots.size(), 2u);
  EXPECT_TRUE(run.robots[0].completed);
  EXPECT_NEAR(run.robots[0].steps.back().true_pose.x, 6.0, 0.1);
  EXPECT_NEAR(run.robots[0].steps.back().true_pose.y, 2.0, 0.1);
  // A turn in place stays at the start (within the motion noise).
  EXPECT_TRUE(run.robots[1].completed);
  EXPECT_NEAR(run.robots[1].steps.back().true_pose.x, 5.0, 0.05);
  EXPECT_NEAR(run.robots[1].steps.back().true_pose.y, 6.0, 0.05);
}

TEST(SceneTest, SameSeedSamePeopleSameRun) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0);
  const FreeSpace fs(spec.world.grid);
  Rng r1(9), r2(9), r3(10);
  const auto p1 = RandomPeople(fs, 6, 0.25, 1.0, {{2, 2}}, 1.0, r1);
  const auto p2 = RandomPeople(fs, 6, 0.25, 1.0, {{2, 2}}, 1.0, r2);
  const auto p3 = RandomPeople(fs, 6, 0.25, 1.0, {{2, 2}}, 1.0, r3);
  ASSERT_EQ(p1.size(), 6u);
  bool differs = false;
  for (size_t i = 0; i < p1.size(); ++i) {
    EXPECT_EQ(p1[i].start, p2[i].start);
    EXPECT_GE((p1[i].start - Eigen::Vector2d(2, 2)).norm(), 1.0);
    differs = differs || p1[i].start != p3[i].start;
  }
  EXPECT_TRUE(differs);
  SceneRobot a = Robot(spec, "a", Pose2D(2, 2, 0));
  const MultiRun x = DriveScene(spec, {a}, p1, 10.0, 4);
  const MultiRun y = DriveScene(spec, {a}, p2, 10.0, 4, {}, 2);
  ASSERT_EQ(x.people_positions, y.people_positions);
  ASSERT_EQ(x.robots[0].steps.size(), y.robots[0].steps.size());
  for (size_t k = 0; k < x.robots[0].steps.size(); ++k) {
    ASSERT_EQ(x.robots[0].steps[k].ranges, y.robots[0].steps[k].ranges);
    ASSERT_EQ(x.robots[0].steps[k].true_pose.theta, y.robots[0].steps[k].true_pose.theta);
  }
}

TEST(SceneTest, AnUnknownPatternNamesTheRobot) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0);
  SceneRobot a = Robot(spec, "scout", Pose2D(2, 2, 0));
  a.pattern = "dance";
  try {
    MakeSceneController(a);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("robot 'scout': unknown pattern 'dance'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace annloc
