#include "annloc/sim/multi_simulator.h"

#include <cmath>
#include <memory>

#include "annloc/common/error.h"
#include "annloc/sim/paths.h"
#include "annloc/sim/test_worlds.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

// A controller that stands still: the scans then show only what moves.
class Stand : public Controller {
 public:
  VelocityCommand Update(const ControllerInput&) override { return {}; }
  bool done() const override { return false; }
  std::string name() const override { return "stand"; }
};

RobotAgent Agent(const WorldSpec& spec, const std::string& name, const Pose2D& start,
                 Controller* c) {
  RobotAgent a;
  a.name = name;
  a.robot = spec.robot;
  a.laser = spec.laser;
  a.start = start;
  a.controller = c;
  return a;
}

TEST(MultiSimulatorTest, OneRobotAloneIsTheSingleRobotSimulator) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, true, false);
  const SimRun want = Drive(spec, "loop", 20.0, 5);
  const MultiSimulator sim(spec);
  const PathPlan plan = PlanPath("loop", sim.free_space(), spec.robot.radius);
  std::unique_ptr<Controller> c = MakePathController(plan);
  const RobotAgent agents[] = {Agent(spec, "r0", plan.start, c.get())};
  const MultiRun got = sim.Drive(agents, {}, 20.0, 5);
  ASSERT_EQ(got.robots.size(), 1u);
  ASSERT_EQ(got.robots[0].steps.size(), want.steps.size());
  for (size_t k = 0; k < want.steps.size(); ++k) {
    ASSERT_EQ(got.robots[0].steps[k].true_pose.x, want.steps[k].true_pose.x);
    ASSERT_EQ(got.robots[0].steps[k].odom_pose.theta, want.steps[k].odom_pose.theta);
    ASSERT_EQ(got.robots[0].steps[k].ranges, want.steps[k].ranges);
  }
}

TEST(MultiSimulatorTest, EachLaserSeesTheOtherRobotAndThePeople) {
  WorldSpec spec = sim_testing::MakeArena(10.0, 8.0);
  spec.laser.range_noise_stddev = 0;
  SimulatorOptions quiet;
  quiet.laser_noise = false;
  const MultiSimulator sim(spec, quiet);
  Stand s0, s1;
  // Robot a faces +x; robot b stands 3 m ahead of it.
  const RobotAgent agents[] = {Agent(spec, "a", Pose2D(3, 4, 0), &s0),
                               Agent(spec, "b", Pose2D(6, 4, kPi), &s1)};
  PersonOptions p;
  p.name = "carol";
  p.speed = 0;
  p.start = {3, 6};  // 2 m to robot a's left
  const MultiRun run = sim.Drive(agents, {p}, 0.5, 1);
  const auto& a0 = run.robots[0].steps[0].ranges;
  const auto& b0 = run.robots[1].steps[0].ranges;
  const int ahead = spec.laser.beams / 2;  // beam at angle 0 (angle_min = -pi)
  const int left = ahead + spec.laser.beams / 4;
  EXPECT_NEAR(a0[ahead], 3.0 - spec.robot.radius, 1e-4);
  EXPECT_NEAR(b0[ahead], 3.0 - spec.robot.radius, 1e-4);
  EXPECT_NEAR(a0[left], 2.0 - p.radius, 1e-4);
  // Without them, the same beams reach the walls.
  const RobotAgent alone[] = {Agent(spec, "a", Pose2D(3, 4, 0), &s0)};
  const MultiRun empty = sim.Drive(alone, {}, 0.5, 1);
  EXPECT_GT(empty.robots[0].steps[0].ranges[ahead], 5.0);
  EXPECT_GT(empty.robots[0].steps[0].ranges[left], 3.5);
}

TEST(MultiSimulatorTest, ThreadsDoNotChangeTheResult) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0);
  const MultiSimulator sim(spec);
  std::vector<PersonOptions> people(4);
  for (int j = 0; j < 4; ++j) people[j].start = {2.0 + 2 * j, 2.0};
  auto run = [&](int threads) {
    const PathPlan plan = PlanPath("loop", sim.free_space(), spec.robot.radius);
    std::unique_ptr<Controller> c0 = MakePathController(plan);
    Stand s1, s2;
    const RobotAgent agents[] = {Agent(spec, "r0", plan.start, c0.get()),
                                 Agent(spec, "r1", Pose2D(5, 6, 0), &s1),
                                 Agent(spec, "r2", Pose2D(8, 6, 1), &s2)};
    return sim.Drive(agents, people, 10.0, 11, threads);
  };
  const MultiRun one = run(1);
  const MultiRun two = run(2);
  for (size_t i = 0; i < 3; ++i) {
    ASSERT_EQ(one.robots[i].steps.size(), two.robots[i].steps.size());
    for (size_t k = 0; k < one.robots[i].steps.size(); ++k) {
      ASSERT_EQ(one.robots[i].steps[k].ranges, two.robots[i].steps[k].ranges);
      ASSERT_EQ(one.robots[i].steps[k].odom_pose.x, two.robots[i].steps[k].odom_pose.x);
    }
  }
  EXPECT_EQ(one.people_positions, two.people_positions);
  EXPECT_EQ(one.people_positions.size(), one.robots[0].steps.size());
}

TEST(MultiSimulatorTest, OverlapsAndMissingControllersAreErrorsNamingTheEntity) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0);
  const MultiSimulator sim(spec);
  Stand s;
  auto message = [&](std::span<const RobotAgent> agents, std::vector<PersonOptions> people) {
    try {
      sim.Drive(agents, std::move(people), 1.0, 1);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const RobotAgent two[] = {Agent(spec, "a", Pose2D(3, 4, 0), &s),
                            Agent(spec, "b", Pose2D(3.2, 4, 0), &s)};
  EXPECT_NE(message(two, {}).find("robot 'b': overlaps robot 'a'"), std::string::npos);
  const RobotAgent none[] = {Agent(spec, "c", Pose2D(3, 4, 0), nullptr)};
  EXPECT_NE(message(none, {}).find("robot 'c': has no controller"), std::string::npos);
  const RobotAgent one[] = {Agent(spec, "a", Pose2D(3, 4, 0), &s)};
  PersonOptions p;
  p.name = "dave";
  p.start = {3.3, 4};
  EXPECT_NE(message(one, {p}).find("robot 'a': overlaps person 'dave'"), std::string::npos);
  const RobotAgent wall[] = {Agent(spec, "w", Pose2D(0.05, 4, 0), &s)};
  EXPECT_NE(message(wall, {}).find("robot 'w': "), std::string::npos);
}

}  // namespace
}  // namespace annloc
