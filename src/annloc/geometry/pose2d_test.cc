#include "annloc/geometry/pose2d.h"

#include "annloc/common/random.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

void ExpectPoseNear(const Pose2D& a, const Pose2D& b, double eps = 1e-12) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(AngleDiff(a.theta, b.theta), 0.0, eps);
}

TEST(Pose2DTest, NormalizeAngleWraps) {
  EXPECT_NEAR(NormalizeAngle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(NormalizeAngle(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(NormalizeAngle(kPi), -kPi, 1e-12);
  EXPECT_NEAR(NormalizeAngle(4 * kPi + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(AngleDiff(DegToRad(1), DegToRad(359)), DegToRad(2), 1e-12);
}

TEST(Pose2DTest, ComposeKnownCase) {
  const Pose2D a{1, 2, kPi / 2};
  const Pose2D b{1, 0, 0};
  ExpectPoseNear(a * b, {1, 3, kPi / 2});
  const Eigen::Vector2d p = a * Eigen::Vector2d(0, 1);
  EXPECT_NEAR(p.x(), 0, 1e-12);
  EXPECT_NEAR(p.y(), 2, 1e-12);
}

TEST(Pose2DTest, InverseAndBetweenAreConsistent) {
  Rng rng(3);
  for (int i = 0; i < 100; ++i) {
    const Pose2D a{Uniform(rng, -5, 5), Uniform(rng, -5, 5), Uniform(rng, -4, 4)};
    const Pose2D b{Uniform(rng, -5, 5), Uniform(rng, -5, 5), Uniform(rng, -4, 4)};
    ExpectPoseNear(a * a.inverse(), Pose2D::Identity(), 1e-9);
    ExpectPoseNear(a * Between(a, b), b, 1e-9);
  }
}

}  // namespace
}  // namespace annloc
