#include "annloc/sim/collection.h"

#include <cmath>
#include <set>

#include "annloc/common/error.h"
#include "annloc/sim/test_worlds.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

TEST(CollectionTest, RotationGivesEvenlySpacedHeadingsAtOnePoint) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, true, false);
  CollectionSpec cs;
  cs.pattern = "rotation";
  cs.rotation.points = {{5.0, 4.0}};
  cs.rotation.headings = 8;
  const Dataset d = Collect(spec, cs, 1);
  ASSERT_EQ(d.size(), 8u);
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(d.samples[k].pose.x, 5.0);
    EXPECT_NEAR(AngleDiff(d.samples[k].pose.theta, 2 * kPi * k / 8), 0.0, 1e-12);
    EXPECT_EQ(d.samples[k].ranges.size(), 360u);
  }
  // A 360-degree scan rotated by 45 degrees is the same scan shifted by 45
  // beams (noise-free, same point).
  cs.laser_noise = false;
  const Dataset q = Collect(spec, cs, 1);
  int close = 0;
  for (int i = 0; i < 360; ++i) {
    close += std::abs(q.samples[1].ranges[i] - q.samples[0].ranges[(i + 45) % 360]) < 0.06;
  }
  EXPECT_GT(close, 340);
  cs.rotation.points = {{0.05, 0.05}};
  EXPECT_THROW(Collect(spec, cs, 1), InputError);
}

TEST(CollectionTest, LineRunsAlongXWithHeadings) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, true, false);
  CollectionSpec cs;
  cs.pattern = "line";
  cs.line.points = 10;
  cs.line.headings = 4;
  const Dataset d = Collect(spec, cs, 1);
  ASSERT_EQ(d.size(), 40u);
  std::set<double> xs;
  for (const Sample& s : d.samples) {
    EXPECT_EQ(s.pose.y, d.samples[0].pose.y);
    xs.insert(s.pose.x);
  }
  EXPECT_EQ(xs.size(), 10u);
  EXPECT_GT(*xs.rbegin() - *xs.begin(), 5.0);
}

TEST(CollectionTest, GridCoversTheFreeSpaceClearOfWalls) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, true, false);
  const FreeSpace fs(spec.world.grid);
  CollectionSpec cs;
  cs.pattern = "grid";
  cs.grid.spacing = 1.0;
  cs.grid.headings = 2;
  const Dataset d = Collect(spec, cs, 1);
  // 10 x 8 lattice at 0.5 + k m; points inside or near the items drop out.
  EXPECT_GT(d.size(), 2u * 60);
  EXPECT_LE(d.size(), 2u * 80);
  for (const Sample& s : d.samples) {
    EXPECT_TRUE(fs.DiscIsFree(s.pose.translation(), spec.robot.radius));
    EXPECT_NEAR(std::fmod(s.pose.x - 0.5 + 100, 1.0), 0.0, 1e-9);
  }
  cs.grid.jitter = 0.2;
  const Dataset j = Collect(spec, cs, 1);
  bool moved = false;
  for (const Sample& s : j.samples) {
    EXPECT_TRUE(fs.DiscIsFree(s.pose.translation(), spec.robot.radius));
    moved |= std::abs(std::fmod(s.pose.x - 0.5 + 100, 1.0)) > 1e-6;
  }
  EXPECT_TRUE(moved);
}

TEST(CollectionTest, RoomsAreSampledInsideEachRoomAndLabelled) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, false, true);
  CollectionSpec cs;
  cs.pattern = "rooms";
  cs.rooms.per_room = 50;
  const Dataset d = Collect(spec, cs, 9);
  ASSERT_EQ(d.size(), 100u);
  ASSERT_EQ(d.meta.room_names, (std::vector<std::string>{"west", "east"}));
  for (size_t i = 0; i < d.size(); ++i) {
    const Sample& s = d.samples[i];
    EXPECT_EQ(s.room, i < 50 ? 0 : 1);
    EXPECT_EQ(s.room == 0, s.pose.x < 5.0);
  }
}

TEST(CollectionTest, RandomPosesAreUniformOverTheFreeArea) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, false, false);
  CollectionSpec cs;
  cs.pattern = "random";
  cs.random.count = 4000;
  cs.laser_noise = false;
  const Dataset d = Collect(spec, cs, 11);
  ASSERT_EQ(d.size(), 4000u);
  // The clear area is x in [0.3, 9.7]: the left half (x < 5) holds a
  // fraction 4.7 / 9.4 = 0.5 of it. Binomial sd = sqrt(0.25 / 4000) = 0.0079;
  // tolerance 4.5 sd (false alarm 7e-6).
  int left = 0;
  for (const Sample& s : d.samples) {
    EXPECT_GE(s.pose.x, 0.3 - 1e-9);
    EXPECT_LE(s.pose.x, 9.7 + 1e-9);
    left += s.pose.x < 5.0;
    EXPECT_EQ(s.room, -1);
  }
  EXPECT_NEAR(left / 4000.0, 0.5, 4.5 * 0.0079);
}

TEST(CollectionTest, MetadataAndReproducibility) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, true, true);
  CollectionSpec cs;
  cs.pattern = "random";
  cs.random.count = 50;
  const Dataset a = Collect(spec, cs, 5), b = Collect(spec, cs, 5), c = Collect(spec, cs, 6);
  EXPECT_EQ(a.meta.seed, 5u);
  EXPECT_EQ(a.meta.world_source, "test-arena");
  EXPECT_EQ(a.meta.spec.pattern, "random");
  EXPECT_EQ(a.meta.laser.beams, spec.laser.beams);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.samples[i].pose.x, b.samples[i].pose.x);
    EXPECT_EQ(a.samples[i].ranges, b.samples[i].ranges);
  }
  EXPECT_NE(a.samples[0].pose.x, c.samples[0].pose.x);
  cs.pattern = "spiral";
  EXPECT_THROW(Collect(spec, cs, 1), InputError);
}

TEST(CollectTest, OcclusionShortensBeamsAndKeepsThePoses) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0);
  CollectionSpec cs;
  cs.pattern = "random";
  cs.random.count = 40;
  cs.laser_noise = false;
  const Dataset clear = Collect(spec, cs, 3);
  cs.occlusion.max_discs = 3;
  const Dataset occluded = Collect(spec, cs, 3);
  ASSERT_EQ(clear.size(), occluded.size());
  int shorter = 0, longer = 0, scans_hit = 0;
  for (size_t i = 0; i < clear.size(); ++i) {
    // The poses come from their own stream: unchanged by the occluders.
    ASSERT_EQ(clear.samples[i].pose.x, occluded.samples[i].pose.x);
    int hit = 0;
    for (size_t b = 0; b < clear.samples[i].ranges.size(); ++b) {
      const float c = clear.samples[i].ranges[b], o = occluded.samples[i].ranges[b];
      if (o > c) ++longer;
      if (o < c) {
        ++hit;
        // A disc 0.6-4 m away of radius <= 0.3 m is read at >= 0.3 m.
        EXPECT_GE(o, 0.3f - 1e-4f);
      }
    }
    shorter += hit;
    scans_hit += hit > 0;
  }
  EXPECT_EQ(longer, 0);
  // With 0-3 discs per scan, P(no disc) = 1/4 (a disc may also fall behind a
  // wall); of 40 scans fewer than 15 hit has probability < 1e-3.
  EXPECT_GE(scans_hit, 15);
  EXPECT_GT(shorter, 0);
  cs.occlusion.min_distance = 5.0;
  EXPECT_THROW(Collect(spec, cs, 3), InputError);
}

TEST(CollectTest, NoOccludersWithoutDiscsAndNoDraws) {
  OcclusionOptions o;
  Rng a(5), b(5);
  EXPECT_TRUE(RandomOccluders(o, {1, 1}, a).empty());
  EXPECT_EQ(Uniform(a, 0, 1), Uniform(b, 0, 1));
  o.max_discs = 4;
  for (int k = 0; k < 50; ++k) {
    for (const Disc& d : RandomOccluders(o, {1, 1}, a)) {
      const double r = (d.center - Eigen::Vector2d(1, 1)).norm();
      EXPECT_GE(r, o.min_distance - 1e-12);
      EXPECT_LE(r, o.max_distance + 1e-12);
      EXPECT_GE(d.radius, o.min_radius);
      EXPECT_LE(d.radius, o.max_radius);
    }
  }
}

TEST(NormalizeScanTest, MapsRangesToTheDocumentedIntervals) {
  const std::vector<float> r{0.0f, 2.0f, 8.0f, 9.0f, -1.0f, NAN};
  std::vector<float> out(r.size());
  NormalizeScan(r, 8.0, out);
  EXPECT_FLOAT_EQ(out[0], -1.0f);
  EXPECT_FLOAT_EQ(out[1], -0.5f);
  EXPECT_FLOAT_EQ(out[2], 1.0f);
  EXPECT_FLOAT_EQ(out[3], 1.0f);
  EXPECT_FLOAT_EQ(out[4], -1.0f);
  EXPECT_FLOAT_EQ(out[5], 1.0f);
  NormalizeScan(r, 8.0, out, ScanScale::kUnit);
  EXPECT_FLOAT_EQ(out[1], 0.25f);
  std::vector<float> small(2);
  EXPECT_THROW(NormalizeScan(r, 8.0, small), InputError);
}

}  // namespace
}  // namespace annloc
