#include "annloc/localization/localizer.h"

#include <sstream>

#include "annloc/common/error.h"
#include "annloc/localization/factory.h"
#include "annloc/localization/localization_test_helpers.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

using ::testing::HasSubstr;
using testing_util::AsymmetricWorld;
using testing_util::NoisyOracle;
using testing_util::TestLaser;

TEST(FactoryTest, BuildsEveryMethod) {
  const OccupancyGrid grid = AsymmetricWorld();
  NoisyOracle oracle(grid, 0.1, 0.05, 0.0, 1);
  LocalizerOptions o;
  o.mcl.max_particles = 200;
  o.hybrid.mcl.max_particles = 200;
  auto dm = std::make_shared<const DistanceMap>(grid, o.mcl.sensor.max_distance);
  const LaserScan scan = Laser(TestLaser()).MakeScan();
  for (const std::string& m : LocalizerMethods()) {
    std::ostringstream log;
    auto loc = MakeLocalizer(m, grid, TestLaser(), o, 77, &oracle, dm, &log);
    ASSERT_NE(loc, nullptr);
    EXPECT_EQ(loc->name(), m);
    EXPECT_THAT(log.str(), HasSubstr("localizer " + m));
    if (m == "mcl" || m == "hybrid") {
      EXPECT_THAT(log.str(), HasSubstr("seed 77"));
    }
    loc->Reset({2.0, 3.0, 0.0}, Eigen::Matrix3d::Identity() * 0.01);
    oracle.set_truth({2.0, 3.0, 0.0});
    const PoseEstimate e = loc->Update({{0, 0, 0}, {0.1, 0, 0}}, scan);
    EXPECT_TRUE(e.valid) << m;
    EXPECT_GE(e.confidence, 0.0);
    EXPECT_LE(e.confidence, 1.0);
    if (m == "markov" || m == "mcl" || m == "hybrid") {
      EXPECT_GT(loc->RuntimeBytes(), dm->ByteSize());
    }
  }
}

TEST(FactoryTest, UnknownMethodAndMissingSource) {
  const OccupancyGrid grid = AsymmetricWorld();
  try {
    MakeLocalizer("amcl", grid, TestLaser(), {}, 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown localization method 'amcl'"));
  }
  EXPECT_THROW(MakeLocalizer("hybrid", grid, TestLaser(), {}, 1), InputError);
  EXPECT_NO_THROW(MakeLocalizer("ekf", grid, TestLaser(), {}, 1));
}

TEST(CheckScanTest, NamesWhatDiffers) {
  const LaserOptions lo = TestLaser();
  LaserScan scan = Laser(lo).MakeScan();
  EXPECT_NO_THROW(CheckScan(scan, lo, "x"));
  scan.angle_increment *= 2;
  EXPECT_THROW(CheckScan(scan, lo, "x"), InputError);
  scan = Laser(lo).MakeScan();
  scan.max_range = 30;
  try {
    CheckScan(scan, lo, "mcl");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("mcl: scan 'max_range'"));
  }
}

TEST(CheckCovarianceTest, RejectsNonPsd) {
  EXPECT_NO_THROW(CheckCovariance(Eigen::Matrix3d::Identity(), "c"));
  Eigen::Matrix3d bad = Eigen::Matrix3d::Identity();
  bad(0, 0) = -1;
  EXPECT_THROW(CheckCovariance(bad, "c"), InputError);
  bad = Eigen::Matrix3d::Identity();
  bad(0, 1) = 0.5;
  EXPECT_THROW(CheckCovariance(bad, "c"), InputError);  // not symmetric
}

TEST(ConfidenceTest, HalfAtTheReferenceSpread) {
  EXPECT_NEAR(ConfidenceFromCovariance(Eigen::Vector3d(0.045, 0.045, 1).asDiagonal(), 0.3), 0.5,
              1e-12);
  EXPECT_EQ(ConfidenceFromCovariance(Eigen::Matrix3d::Zero(), 0.3), 1.0);
}

}  // namespace
}  // namespace annloc
