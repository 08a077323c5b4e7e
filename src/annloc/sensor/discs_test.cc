#include "annloc/sensor/discs.h"

#include <cmath>
#include <limits>
#include <vector>

#include "annloc/common/random.h"
#include "annloc/geometry/pose2d.h"
#include "annloc/sensor/laser.h"
#include "annloc/sensor/ray_caster.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

TEST(RayDiscDistanceTest, AnalyticDistances) {
  const Disc disc{{5.0, 0.0}, 1.0};
  EXPECT_NEAR(RayDiscDistance({0.0, 0.0}, 1.0, 0.0, disc), 4.0, 1e-12);
  // Tangent-ish ray at height 0.6: enters at x = 5 - sqrt(1 - 0.36) = 4.2.
  EXPECT_NEAR(RayDiscDistance({0.0, 0.6}, 1.0, 0.0, disc), 4.2, 1e-12);
  EXPECT_LT(RayDiscDistance({0.0, 1.01}, 1.0, 0.0, disc), 0.0);  // passes above
  EXPECT_LT(RayDiscDistance({0.0, 0.0}, -1.0, 0.0, disc), 0.0);  // points away
  EXPECT_EQ(RayDiscDistance({5.2, 0.1}, 1.0, 0.0, disc), 0.0);   // inside
  // Diagonal: from the origin along 45 degrees to a disc centred on the ray.
  const double s = std::sqrt(0.5);
  EXPECT_NEAR(RayDiscDistance({0.0, 0.0}, s, s, Disc{{3.0, 3.0}, 0.5}), std::sqrt(18.0) - 0.5,
              1e-12);
}

// Brute force over every beam and disc, as the reference.
std::vector<double> BruteForce(const Eigen::Vector2d& origin, double heading, double angle_min,
                               double inc, int beams, const std::vector<Disc>& discs,
                               double max_range) {
  std::vector<double> r(beams, max_range);
  for (int i = 0; i < beams; ++i) {
    const double a = heading + angle_min + i * inc;
    for (const Disc& d : discs) {
      const double t = RayDiscDistance(origin, std::cos(a), std::sin(a), d);
      if (t >= 0 && t < r[i]) r[i] = t;
    }
  }
  return r;
}

TEST(OccludeByDiscsTest, MatchesBruteForceOnRandomFans) {
  Rng rng(7);
  struct Fan {
    double fov;
    int beams;
  };
  // 360-degree, 180-degree at 1 and 0.5 degrees, 270 degrees; the 360 fan
  // wraps, so discs behind the robot straddle beam 0 and the last beam.
  const std::vector<Fan> fans = {{2 * kPi, 360}, {kPi, 181}, {kPi, 361}, {1.5 * kPi, 1081}};
  int hits = 0;
  for (const Fan& fan : fans) {
    const double inc = fan.fov >= 2 * kPi ? fan.fov / fan.beams : fan.fov / (fan.beams - 1);
    const double angle_min = -0.5 * fan.fov;
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::Vector2d origin(Uniform(rng, -1, 1), Uniform(rng, -1, 1));
      const double heading = Uniform(rng, -kPi, kPi);
      std::vector<Disc> discs;
      const int n = 1 + static_cast<int>(UniformIndex(rng, 6));
      for (int k = 0; k < n; ++k) {
        Disc d{{Uniform(rng, -8, 8), Uniform(rng, -8, 8)}, Uniform(rng, 0.1, 0.6)};
        if ((d.center - origin).norm() > d.radius + 0.05) discs.push_back(d);
      }
      const std::vector<double> want =
          BruteForce(origin, heading, angle_min, inc, fan.beams, discs, 10.0);
      std::vector<double> got(fan.beams, 10.0);
      OccludeByDiscs(origin, heading, angle_min, inc, fan.beams, discs, got.data());
      for (int i = 0; i < fan.beams; ++i) {
        // Beam directions are stepped by rotation: equal to rounding.
        ASSERT_NEAR(got[i], want[i], 1e-9) << "beam " << i << " of " << fan.beams;
        hits += want[i] < 10.0;
      }
    }
  }
  EXPECT_GT(hits, 1000);  // the discs were actually in view
}

TEST(OccludeByDiscsTest, OriginInsideADiscBlindsTheScan) {
  std::vector<double> r(10, 5.0);
  const std::vector<Disc> discs = {{{0.1, 0.0}, 0.3}};
  OccludeByDiscs({0.0, 0.0}, 0.0, -kPi, 2 * kPi / 10, 10, discs, r.data());
  for (double v : r) EXPECT_EQ(v, 0.0);
}

TEST(LaserDiscsTest, APersonInFrontShortensTheBeamsAndNothingElse) {
  // An empty 10 m x 10 m grid: every beam reads max range without the disc.
  OccupancyGrid grid(200, 200, 0.05, Pose2D(-5, -5, 0));
  const RayCaster caster(grid, RayCasterOptions{.unknown_is_occupied = false});
  LaserOptions o;
  o.max_range = 4.0;
  o.beams = 360;
  const Laser laser(o);
  std::vector<float> plain(360), seen(360);
  laser.ScanInto(caster, Pose2D(0, 0, 0), nullptr, plain.data());
  const std::vector<Disc> person = {{{2.0, 0.0}, 0.25}};
  laser.ScanInto(caster, Pose2D(0, 0, 0), nullptr, seen.data(), person);
  int shortened = 0;
  for (int i = 0; i < 360; ++i) {
    const double a = o.BeamAngle(i);
    const double t = RayDiscDistance({0, 0}, std::cos(a), std::sin(a), person[0]);
    if (t >= 0) {
      EXPECT_NEAR(seen[i], t, 1e-5);
      ++shortened;
    } else {
      EXPECT_EQ(seen[i], plain[i]);
    }
  }
  // asin(0.25 / 2) = 7.18 degrees each side: 14 or 15 one-degree beams.
  EXPECT_GE(shortened, 14);
  EXPECT_LE(shortened, 15);
  // With noise on, no discs: the same draws as the overload without discs.
  Rng a(3), b(3);
  laser.ScanInto(caster, Pose2D(0.1, 0.2, 0.3), &a, plain.data());
  laser.ScanInto(caster, Pose2D(0.1, 0.2, 0.3), &b, seen.data(), {});
  EXPECT_EQ(plain, seen);
}

// A scan among discs is the full cast shortened by the discs, bit for bit: a
// grid with random walls, random poses and discs (some behind walls, some
// straddling beam 0), noise off.
TEST(LaserDiscsTest, AScanAmongDiscsIsTheFullCastShortenedByThem) {
  Rng rng(11);
  OccupancyGrid grid(160, 160, 0.05, Pose2D(-4, -4, 0));
  for (int k = 0; k < 400; ++k) {
    const int x = static_cast<int>(UniformIndex(rng, 160));
    const int y = static_cast<int>(UniformIndex(rng, 160));
    for (int d = 0; d < 6; ++d) grid.Set({std::min(x + d, 159), y}, CellState::kOccupied);
  }
  const RayCaster caster(grid);
  LaserOptions o;
  o.max_range = 6.0;
  const Laser laser(o);
  std::vector<double> full(static_cast<size_t>(o.beams));
  std::vector<float> got(static_cast<size_t>(o.beams));
  int shortened = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const Pose2D pose(Uniform(rng, -2, 2), Uniform(rng, -2, 2), Uniform(rng, -kPi, kPi));
    std::vector<Disc> discs;
    for (int k = 0; k < 8; ++k) {
      Disc d{{Uniform(rng, -4, 4), Uniform(rng, -4, 4)}, Uniform(rng, 0.1, 0.4)};
      if ((d.center - pose.translation()).norm() > d.radius) discs.push_back(d);
    }
    std::vector<double> cos_beam, sin_beam;
    for (int i = 0; i < o.beams; ++i) {
      cos_beam.push_back(std::cos(o.BeamAngle(i)));
      sin_beam.push_back(std::sin(o.BeamAngle(i)));
    }
    caster.CastFan(pose.translation(), pose.theta, cos_beam.data(), sin_beam.data(), o.beams,
                   o.max_range, full.data());
    const std::vector<double> cast = full;
    OccludeByDiscs(pose.translation(), pose.theta, o.BeamAngle(0), o.angle_increment(), o.beams,
                   discs, full.data());
    laser.ScanInto(caster, pose, nullptr, got.data(), discs);
    for (int i = 0; i < o.beams; ++i) {
      const double want = full[i] < o.min_range ? o.max_range : full[i];
      ASSERT_EQ(got[i], static_cast<float>(want)) << "trial " << trial << " beam " << i;
      shortened += full[i] < cast[i];
    }
  }
  EXPECT_GT(shortened, 500);  // the discs were in view
}

}  // namespace
}  // namespace annloc
