#include "annloc/io/world_file.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <string>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/map_server.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace annloc::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string InputErrorMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

class WorldFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("annloc_world_file_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    // A 4 m x 2 m floorplan bitmap of 40 x 20 pixels, all free.
    std::string pgm = "P5\n40 20\n255\n";
    pgm.append(40 * 20, static_cast<char>(254));
    WriteFileAtomic(dir_ / "floor.pgm", pgm);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& content) const {
    WriteFileAtomic(dir_ / name, content);
    return (dir_ / name).string();
  }
  fs::path dir_;
};

TEST_F(WorldFileTest, FullWorldFile) {
  const std::string path = Write("w.yaml", R"(name: test
description: a test world
map: {image: floor.pgm, size: [4.0, 2.0], origin: [1.0, -1.0, 0]}
items:
  - {name: box, shape: rectangle, pose: [2.0, 0.0, 90], size: [0.4, 0.2]}
  - {name: drum, shape: circle, pose: [4.0, 0.5, 0], radius: 0.15}
rooms:
  - {name: west, polygon: [[1, -1], [3, -1], [3, 1], [1, 1]]}
  - {name: gap, door: true, polygon: [[2.8, -1], [3.2, -1], [3.2, 1], [2.8, 1]]}
laser: {preset: sick, beams: 91, max_range: 5.5, noise: 0.02, dropout: 0.1,
        mount: [0.1, 0, 0], min_range: 0.1, fov_deg: 90}
robot:
  radius: 0.3
  max_linear_speed: 1.0
  max_angular_speed: 2.0
  dt: 0.05
  odometry_noise: {alpha1: 0.1, alpha2: 0.2, alpha3: 0.3, alpha4: 0.4}
)");
  const WorldSpec spec = LoadWorld(path);
  EXPECT_EQ(spec.world.name, "test");
  EXPECT_EQ(spec.source, path);
  const OccupancyGrid& g = spec.world.grid;
  EXPECT_EQ(g.width(), 40);
  EXPECT_NEAR(g.resolution(), 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(g.origin().x, 1.0);
  // The box is rotated by 90 degrees: 0.2 m along x, 0.4 m along y.
  EXPECT_TRUE(g.IsOccupied(g.WorldToCell({2.05, 0.15})));
  EXPECT_FALSE(g.IsOccupied(g.WorldToCell({2.15, 0.05})));
  EXPECT_TRUE(g.IsOccupied(g.WorldToCell({4.0, 0.5})));
  ASSERT_EQ(spec.world.items.size(), 2u);
  EXPECT_EQ(spec.world.items[1].shape, Item::Shape::kCircle);
  EXPECT_NEAR(spec.world.items[0].pose.theta, kPi / 2, 1e-12);
  ASSERT_EQ(spec.world.rooms.size(), 2u);
  EXPECT_TRUE(spec.world.rooms[1].is_door);
  EXPECT_EQ(spec.world.RoomAt({1.5, 0.0}), 0);
  EXPECT_EQ(spec.laser.beams, 91);
  EXPECT_NEAR(spec.laser.fov, kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(spec.laser.max_range, 5.5);
  EXPECT_DOUBLE_EQ(spec.laser.min_range, 0.1);
  EXPECT_DOUBLE_EQ(spec.laser.range_noise_stddev, 0.02);
  EXPECT_DOUBLE_EQ(spec.laser.dropout_probability, 0.1);
  EXPECT_DOUBLE_EQ(spec.laser.mount.x, 0.1);
  EXPECT_DOUBLE_EQ(spec.robot.radius, 0.3);
  EXPECT_DOUBLE_EQ(spec.robot.dt, 0.05);
  EXPECT_DOUBLE_EQ(spec.robot.odometry_noise.alpha4, 0.4);
}

TEST_F(WorldFileTest, BareMapServerYamlGetsDefaults) {
  const std::string path = Write("plain.yaml", "image: floor.pgm\nresolution: 0.05\n");
  const WorldSpec spec = LoadWorld(path);
  EXPECT_EQ(spec.world.name, "plain");
  EXPECT_EQ(spec.world.grid.width(), 40);
  EXPECT_EQ(spec.laser.beams, LaserOptions().beams);
  EXPECT_TRUE(spec.world.items.empty());
  // A world file may reference it too.
  const WorldSpec w = LoadWorld(Write("w.yaml", "map: {yaml: plain.yaml}\n"));
  EXPECT_EQ(w.world.grid.states(), spec.world.grid.states());
}

TEST_F(WorldFileTest, ErrorsNameFileLineAndKey) {
  auto expect_error = [&](const std::string& text, const std::string& expected) {
    const std::string path = Write("e.yaml", text);
    EXPECT_THAT(InputErrorMessage([&] { LoadWorld(path); }), HasSubstr(expected)) << text;
  };
  expect_error("map: {image: floor.pgm, size: [4, 2]}\ncolour: red\n",
               "e.yaml:2: unknown key 'colour' in world");
  expect_error("map: {image: floor.pgm, size: [4, 2], scale: 2}\n",
               "e.yaml:1: unknown key 'scale' in map");
  expect_error("map: {image: floor.pgm, size: [4, 3]}\n", "non-square pixels");
  expect_error("map: {image: nope.pgm, size: [4, 2]}\n", "nope.pgm' does not exist");
  expect_error("name: x\n", "missing key 'map'");
  expect_error(
      "map: {image: floor.pgm, size: [4, 2]}\nitems:\n  - {shape: circle, pose: [1, 1, 0]}\n",
      "e.yaml:3: circle item '' needs 'radius'");
  expect_error(
      "map: {image: floor.pgm, size: [4, 2]}\nitems:\n  - {shape: blob, pose: [1, 1, 0]}\n",
      "e.yaml:3: 'shape' must be rectangle or circle");
  expect_error(
      "map: {image: floor.pgm, size: [4, 2]}\nitems:\n  - {pose: [1, 1, 0], size: [1, 1], weight: "
      "3}\n",
      "e.yaml:3: unknown key 'weight' in item");
  expect_error("map: {image: floor.pgm, size: [4, 2]}\nlaser:\n  beams: many\n",
               "e.yaml:3: 'beams' must be an integer");
  expect_error("map: {image: floor.pgm, size: [4, 2]}\nlaser:\n  beams: 0\n",
               "e.yaml:3: laser: 'beams'");
  expect_error("map: {image: floor.pgm, size: [4, 2]}\nlaser: {preset: lidar9000}\n",
               "unknown laser preset 'lidar9000'");
  expect_error("map: {image: floor.pgm, size: [4, 2]}\nrobot:\n  odometry_noise: {alpha5: 1}\n",
               "e.yaml:3: unknown key 'alpha5' in odometry_noise");
  expect_error("map: {image: floor.pgm, size: [4, 2]}\nrobot: {radius: -1}\n",
               "robot: 'radius' must be > 0");
  expect_error(
      "map: {image: floor.pgm, size: [4, 2]}\nrooms:\n  - {name: a, polygon: [[0, 0], [1, 1]]}\n",
      "e.yaml:3: 'polygon' must be a list of at least 3");
  expect_error(
      "map: {image: floor.pgm, size: [4, 2]}\nrooms:\n  - {name: a, door: maybe, polygon: [[0, 0], "
      "[1, 0], [1, 1]]}\n",
      "e.yaml:3: 'door' must be true or false");
  EXPECT_THAT(InputErrorMessage([] { LoadWorld("no-such-world"); }),
              HasSubstr("unknown world 'no-such-world' (built-in: arena"));
  EXPECT_THAT(InputErrorMessage([&] { LoadWorld((dir_ / "missing.yaml").string()); }),
              HasSubstr("missing.yaml' does not exist"));
}

TEST(BuiltinWorldsTest, AllLoadAndHaveTheirContent) {
  const std::vector<std::string> names = BuiltinWorldNames();
  for (const char* expected : {"arena", "arena-items", "rooms", "willow"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  }
  const WorldSpec arena = LoadWorld("arena");
  EXPECT_EQ(arena.world.grid.width(), 200);
  EXPECT_NEAR(arena.world.grid.resolution(), 0.05, 1e-12);
  EXPECT_EQ(arena.laser.beams, 360);
  EXPECT_TRUE(arena.world.grid.IsFreeAt({5.0, 5.0}));
  EXPECT_TRUE(arena.world.grid.IsOccupied(arena.world.grid.WorldToCell({0.02, 5.0})));
  const WorldSpec items = LoadWorld("arena-items");
  EXPECT_GE(items.world.items.size(), 5u);
  EXPECT_GT(items.world.grid.CountState(CellState::kOccupied),
            arena.world.grid.CountState(CellState::kOccupied));
  const WorldSpec rooms = LoadWorld("rooms");
  EXPECT_GE(rooms.world.RoomNames().size(), 4u);
  int doors = 0;
  for (size_t i = 0; i < rooms.world.rooms.size(); ++i) {
    const Room& r = rooms.world.rooms[i];
    const Eigen::Vector2d c = r.area.Centroid();
    // Door centres are free (the gap is open); room centroids are free and
    // labelled with their own room.
    EXPECT_TRUE(rooms.world.grid.IsFreeAt(c)) << r.name;
    if (r.is_door) {
      ++doors;
    } else {
      EXPECT_EQ(rooms.world.RoomAt(c), static_cast<int>(i)) << r.name;
    }
  }
  EXPECT_GE(doors, 4);
  const WorldSpec willow = LoadWorld("willow");
  EXPECT_EQ(willow.world.grid.width(), 584);
  EXPECT_EQ(willow.world.grid.height(), 526);
  EXPECT_GT(willow.world.grid.CountState(CellState::kFree), 100000);
}

TEST(LaserOverridesTest, PresetThenFields) {
  LaserOptions base;
  base.mount = {0.2, 0, 0};
  LaserOverrides o;
  o.preset = "sick";
  o.beams = 45;
  o.noise = 0.0;
  const LaserOptions l = ApplyLaserOverrides(base, o);
  EXPECT_EQ(l.beams, 45);
  EXPECT_NEAR(l.fov, kPi, 1e-12);
  EXPECT_DOUBLE_EQ(l.mount.x, 0.2);
  EXPECT_DOUBLE_EQ(l.range_noise_stddev, 0.0);
  LaserOverrides bad;
  bad.max_range = -1;
  EXPECT_THROW(ApplyLaserOverrides(base, bad), InputError);
}

}  // namespace
}  // namespace annloc::io
