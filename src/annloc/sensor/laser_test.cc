#include "annloc/sensor/laser.h"

#include "annloc/common/error.h"
#include "annloc/sensor/ray_caster.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

TEST(LaserTest, BeamGeometryOfPresets) {
  const LaserOptions full = LaserPreset("360");
  EXPECT_NEAR(full.angle_increment(), DegToRad(1.0), 1e-12);
  EXPECT_NEAR(full.BeamAngle(0), -kPi, 1e-12);
  const LaserOptions sick = LaserPreset("sick");
  EXPECT_EQ(sick.beams, 181);
  EXPECT_NEAR(sick.BeamAngle(180), kPi / 2, 1e-12);
  EXPECT_THROW(LaserPreset("nope"), InputError);
}

TEST(LaserTest, NoiseFreeScanInCorridor) {
  // A 1 m wide corridor along x, walls one cell thick on cell boundaries.
  OccupancyGrid g(100, 12, 0.1);
  for (int x = 0; x < 100; ++x) {
    g.Set({x, 0}, CellState::kOccupied);
    g.Set({x, 11}, CellState::kOccupied);
  }
  const RayCaster caster(g);
  LaserOptions o = LaserPreset("sick");
  o.range_noise_stddev = 0.0;
  const Laser laser(o);
  // Robot at y = 0.6 facing +x: beam 0 looks right (-y), beam 180 left (+y).
  const LaserScan scan = laser.Scan(caster, {5.0, 0.6, 0.0}, nullptr);
  EXPECT_NEAR(scan.ranges[0], 0.5, 1e-5);
  EXPECT_NEAR(scan.ranges[180], 0.5, 1e-5);
  // Straight ahead the ray leaves the grid at x = 10 m: no return.
  EXPECT_FLOAT_EQ(scan.ranges[90], 8.0f);
}

TEST(LaserTest, InvalidOptionsAreRejected) {
  LaserOptions o;
  o.beams = 0;
  EXPECT_THROW(o.Validate(), InputError);
  o = LaserOptions();
  o.max_range = 0.01;
  EXPECT_THROW(o.Validate(), InputError);
}

}  // namespace
}  // namespace annloc
