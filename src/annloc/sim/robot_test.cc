#include "annloc/sim/robot.h"

#include <cmath>

#include "annloc/common/error.h"
#include "annloc/sim/test_worlds.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

RobotOptions NoiseFree() {
  RobotOptions o;
  o.odometry_noise = OdometryNoise::None();
  return o;
}

TEST(UnicycleTest, ExactArcAndLine) {
  // Quarter circle of radius 1: v = pi/2, omega = pi/2 for 1 s.
  const Pose2D p = IntegrateUnicycle({0, 0, 0}, {kPi / 2, kPi / 2}, 1.0);
  EXPECT_NEAR(p.x, 1.0, 1e-12);
  EXPECT_NEAR(p.y, 1.0, 1e-12);
  EXPECT_NEAR(p.theta, kPi / 2, 1e-12);
  const Pose2D q = IntegrateUnicycle({1, 2, kPi / 2}, {0.5, 0.0}, 2.0);
  EXPECT_NEAR(q.x, 1.0, 1e-12);
  EXPECT_NEAR(q.y, 3.0, 1e-12);
  // Ten small steps equal one big step (exact integration).
  Pose2D r{0, 0, 0.3};
  for (int i = 0; i < 10; ++i) r = IntegrateUnicycle(r, {0.4, -0.7}, 0.1);
  const Pose2D s = IntegrateUnicycle({0, 0, 0.3}, {0.4, -0.7}, 1.0);
  EXPECT_NEAR(r.x, s.x, 1e-12);
  EXPECT_NEAR(r.y, s.y, 1e-12);
  EXPECT_NEAR(r.theta, s.theta, 1e-12);
}

TEST(DecomposeMotionTest, ReverseIsANegativeTranslation) {
  const OdometryDelta d = DecomposeMotion({0, 0, 0}, {-0.1, 0, 0}, true);
  EXPECT_NEAR(d.rot1, 0.0, 1e-12);
  EXPECT_NEAR(d.trans, -0.1, 1e-12);
  EXPECT_NEAR(d.rot2, 0.0, 1e-12);
  const Pose2D back = d.ApplyTo({0, 0, 0});
  EXPECT_NEAR(back.x, -0.1, 1e-12);
  EXPECT_NEAR(back.theta, 0.0, 1e-12);
}

TEST(RobotTest, DrivesAndClampsSpeeds) {
  const WorldSpec spec = sim_testing::MakeArena();
  const FreeSpace fs(spec.world.grid);
  Robot robot(fs, NoiseFree(), {2.0, 4.0, 0.0});
  Rng rng(1);
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(robot.Step({10.0, 0.0}, rng));
  // Clamped to 0.5 m/s: 1 s at 0.5 m/s.
  EXPECT_NEAR(robot.true_pose().x, 2.5, 1e-9);
  EXPECT_EQ(robot.command().v, 0.5);
  EXPECT_NEAR(robot.time(), 1.0, 1e-12);
  // Noise-free odometry equals the truth.
  EXPECT_NEAR(robot.odom_pose().x, robot.true_pose().x, 1e-12);
  robot.Step({0.0, -100.0}, rng);
  EXPECT_EQ(robot.command().omega, -1.5);
  EXPECT_NEAR(robot.true_pose().theta, -0.15, 1e-12);
}

TEST(RobotTest, StallsAgainstAWallInTheLastFreePose) {
  const WorldSpec spec = sim_testing::MakeArena();
  const FreeSpace fs(spec.world.grid);
  // The east wall's inner face is at x = 9.9 m; radius 0.2.
  Robot robot(fs, NoiseFree(), {9.0, 4.0, 0.0});
  Rng rng(1);
  int first_stall = -1;
  for (int i = 0; i < 40; ++i) {
    if (robot.Step({0.5, 0.0}, rng) && first_stall < 0) first_stall = i;
  }
  ASSERT_GE(first_stall, 0);
  EXPECT_TRUE(robot.stalled());
  EXPECT_GT(robot.stall_count(), 0);
  // It stopped short of the wall but within one step of it.
  EXPECT_LE(robot.true_pose().x, 9.9 - 0.2);
  EXPECT_GT(robot.true_pose().x, 9.9 - 0.2 - 0.05 - 1e-9);
  EXPECT_TRUE(robot.PoseIsFree(robot.true_pose()));
  // Turning in place is still possible, and backing away works.
  EXPECT_FALSE(robot.Step({0.0, 1.0}, rng));
  EXPECT_FALSE(robot.Step({-0.5, 0.0}, rng));
}

TEST(RobotTest, RejectsACollidingStart) {
  const WorldSpec spec = sim_testing::MakeArena();
  const FreeSpace fs(spec.world.grid);
  EXPECT_THROW(Robot(fs, RobotOptions{}, {0.15, 4.0, 0.0}), InputError);
  RobotOptions bad;
  bad.dt = 0;
  EXPECT_THROW(Robot(fs, bad, {5, 4, 0}), InputError);
}

TEST(RobotTest, OdometryDriftsReproduciblyAndTrueMotionIsUnaffected) {
  const WorldSpec spec = sim_testing::MakeArena();
  const FreeSpace fs(spec.world.grid);
  RobotOptions o;
  o.odometry_noise = {0.01, 0.005, 0.01, 0.005};
  Robot a(fs, o, {2.0, 4.0, 0.0}), b(fs, o, {2.0, 4.0, 0.0});
  Robot exact(fs, NoiseFree(), {2.0, 4.0, 0.0});
  Rng ra(3), rb(3), re(3);
  for (int i = 0; i < 100; ++i) {
    const VelocityCommand c{0.3, i < 50 ? 0.4 : -0.4};
    a.Step(c, ra);
    b.Step(c, rb);
    exact.Step(c, re);
  }
  EXPECT_EQ(a.odom_pose().x, b.odom_pose().x);
  EXPECT_EQ(a.odom_pose().theta, b.odom_pose().theta);
  EXPECT_EQ(a.true_pose().x, exact.true_pose().x);
  EXPECT_GT(Distance(a.odom_pose(), a.true_pose()), 1e-3);
  EXPECT_NEAR(a.distance(), 3.0, 1e-9);
}

// Dead-reckoning drift over a straight 2 m drive in 20 steps of 0.1 m with
// alpha3 only: each step's translation error has variance alpha3 * 0.01, so
// the final x error has variance 20 * alpha3 * 0.01. Over 4000 seeds the
// sample variance must match within 4.5 sd (sd = var * sqrt(2/N)); false
// alarm 7e-6, fixed seeds.
TEST(RobotTest, StraightLineDriftVarianceMatchesModel) {
  const WorldSpec spec = sim_testing::MakeArena();
  const FreeSpace fs(spec.world.grid);
  RobotOptions o;
  o.odometry_noise = {0.0, 0.0, 0.02, 0.0};
  o.max_linear_speed = 1.0;
  constexpr int kN = 4000;
  double sum = 0, sum2 = 0;
  for (int s = 0; s < kN; ++s) {
    Robot r(fs, o, {2.0, 4.0, 0.0});
    Rng rng(DeriveSeed(99, s));
    for (int i = 0; i < 20; ++i) r.Step({1.0, 0.0}, rng);
    const double e = r.odom_pose().x - r.true_pose().x;
    sum += e;
    sum2 += e * e;
  }
  const double var = 20 * 0.02 * 0.01;
  const double mean = sum / kN;
  EXPECT_NEAR(mean, 0.0, 4.5 * std::sqrt(var / kN));
  EXPECT_NEAR((sum2 - kN * mean * mean) / (kN - 1), var, 4.5 * var * std::sqrt(2.0 / kN));
}

}  // namespace
}  // namespace annloc
