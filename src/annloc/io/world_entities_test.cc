#include "annloc/io/world_entities.h"

#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/carmen.h"
#include "annloc/io/world_file.h"
#include "annloc/sim/scene.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace annloc::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A 10 m x 6 m floor (0.1 m pixels) with a wall x in [5.0, 5.2] m, y in
// [2, 6] m: the two halves meet below y = 2 m.
class WorldEntitiesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("annloc_world_entities_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    std::string pgm = "P5\n100 60\n255\n";
    for (int row = 0; row < 60; ++row) {
      for (int col = 0; col < 100; ++col) {
        pgm.push_back(static_cast<char>(row < 40 && (col == 50 || col == 51) ? 0 : 254));
      }
    }
    WriteFileAtomic(dir_ / "floor.pgm", pgm);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string World(const std::string& entities) const {
    const std::string text =
        "map: {image: floor.pgm, size: [10.0, 6.0]}\n"
        "laser: {preset: \"360\"}\n" +
        entities;
    WriteFileAtomic(dir_ / "w.yaml", text);
    return (dir_ / "w.yaml").string();
  }
  std::string Error(const std::string& entities) const {
    try {
      LoadWorld(World(entities));
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no InputError)";
  }
  fs::path dir_;
};

const char* kGood = R"(robots:
  - name: a
    start: [2, 4, 0]
    laser: {preset: sick, noise: 0}
    robot: {radius: 0.3, odometry_noise: {alpha1: 0.3}}
    path: [[2, 1], [8, 1]]
    laps: 2
  - {name: b, start: [8, 4, 90], laser: {preset: "360", beams: 90}, pattern: rotate, turns: 3}
people:
  - {name: ann, speed: 0.5, path: [[1, 0.5], [9, 0.5]]}
  - {name: bob, radius: 0.3, start: [7, 3]}
movables:
  - {name: cart, position: [3, 3], radius: 0.4}
)";

TEST_F(WorldEntitiesTest, ReadsRobotsPeopleAndMovables) {
  const WorldSpec spec = LoadWorld(World(kGood));
  ASSERT_EQ(spec.robots.size(), 2u);
  const SceneRobot& a = spec.robots[0];
  EXPECT_EQ(a.name, "a");
  EXPECT_EQ(a.laser.beams, LaserPreset("sick").beams);
  EXPECT_EQ(a.laser.range_noise_stddev, 0.0);
  EXPECT_EQ(a.robot.radius, 0.3);
  EXPECT_EQ(a.robot.odometry_noise.alpha1, 0.3);
  EXPECT_EQ(a.start.x, 2.0);
  ASSERT_EQ(a.path.size(), 2u);
  EXPECT_EQ(a.path[1], Eigen::Vector2d(8, 1));
  EXPECT_EQ(a.laps, 2);
  const SceneRobot& b = spec.robots[1];
  EXPECT_EQ(b.laser.beams, 90);
  EXPECT_EQ(b.pattern, "rotate");
  EXPECT_EQ(b.turns, 3);
  EXPECT_NEAR(b.start.theta, kPi / 2, 1e-12);
  EXPECT_EQ(b.robot.radius, spec.robot.radius);  // the world's robot
  ASSERT_EQ(spec.people.size(), 3u);
  EXPECT_EQ(spec.people[0].waypoints.size(), 2u);
  EXPECT_EQ(spec.people[0].speed, 0.5);
  EXPECT_EQ(spec.people[1].start, Eigen::Vector2d(7, 3));
  EXPECT_EQ(spec.people[1].radius, 0.3);
  EXPECT_EQ(spec.people[2].name, "cart");
  EXPECT_EQ(spec.people[2].speed, 0.0);
  EXPECT_EQ(spec.people[2].radius, 0.4);
}

TEST_F(WorldEntitiesTest, BadEntitiesNameTheEntityAndTheLine) {
  // Robot b starts 0.3 m from robot a (radii 0.2 + 0.2).
  EXPECT_THAT(Error("robots:\n"
                    "  - {name: a, start: [2, 4, 0], laser: {preset: sick}, pattern: stand}\n"
                    "  - {name: b, start: [2.3, 4, 0], laser: {preset: sick}, pattern: stand}\n"),
              HasSubstr("w.yaml:5: robot 'b' overlaps robot 'a' at the start"));
  EXPECT_THAT(Error("robots:\n  - {name: a, start: [2, 4, 0], pattern: stand}\n"),
              HasSubstr("w.yaml:4: robot 'a' has no laser"));
  EXPECT_THAT(Error("robots:\n  - {name: a, start: [5.1, 4, 0], laser: {preset: sick}, "
                    "pattern: stand}\n"),
              HasSubstr("w.yaml:4: robot 'a' starts inside a wall"));
  EXPECT_THAT(Error("robots:\n  - name: a\n    start: [2, 4, 0]\n    laser: {preset: sick}\n"
                    "    path: [[2, 3], [8, 3]]\n"),
              HasSubstr("w.yaml:7: robot 'a': the path to point 1 (8, 3) leaves the free space"));
  EXPECT_THAT(Error("people:\n  - {name: ann, start: [5.1, 3]}\n"),
              HasSubstr("w.yaml:4: person 'ann' is inside a wall or off the map at (5.1, 3)"));
  EXPECT_THAT(Error("people:\n  - name: ann\n    path: [[2, 4], [8, 4]]\n"),
              HasSubstr("w.yaml:5: person 'ann': the leg from waypoint 0 (2, 4) to 1 (8, 4) "
                        "leaves the free space"));
  EXPECT_THAT(Error("people:\n  - {name: ann, start: [2, 4], path: [[1, 1], [2, 1]]}\n"),
              HasSubstr("w.yaml:4: person 'ann' needs exactly one of 'path'"));
  EXPECT_THAT(Error("people:\n  - {name: ann, start: [2, 4], speed: 9}\n"),
              HasSubstr("w.yaml:4: person 'ann': 'speed' must be in [0, 3] m/s"));
  EXPECT_THAT(Error("robots:\n  - {name: a, start: [2, 4, 0], laser: {preset: sick}, "
                    "pattern: stand}\npeople:\n  - {name: ann, start: [2.2, 4]}\n"),
              HasSubstr("w.yaml:6: person 'ann' overlaps robot 'a' at the start"));
  EXPECT_THAT(Error("movables:\n  - {name: cart, position: [20, 3]}\n"),
              HasSubstr("w.yaml:4: movable item 'cart' is inside a wall or off the map"));
  EXPECT_THAT(Error("robots:\n  - {name: a, start: [2, 4, 0], laser: {preset: sick}, "
                    "pattern: dance}\n"),
              HasSubstr("w.yaml:4: robot 'a': unknown pattern 'dance'"));
  EXPECT_THAT(Error("robots:\n  - {name: a, start: [2, 4, 0], laser: {preset: sick}, "
                    "pattern: stand, wheels: 3}\n"),
              HasSubstr("unknown key 'wheels' in robot"));
}

TEST_F(WorldEntitiesTest, OneLogPerRobotWithItsTruthAndAViewOfEveryAgent) {
  WorldSpec spec = LoadWorld(World(kGood));
  const MultiRun run = DriveScene(spec, spec.robots, spec.people, 5.0, 3);
  const std::vector<fs::path> paths = SceneLogPaths(dir_ / "run.log.gz", run);
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(paths[0].filename(), "run.a.log.gz");
  EXPECT_EQ(paths[1].filename(), "run.b.log.gz");
  WriteSceneLogs(dir_ / "run.log.gz", run, 100.0);
  for (size_t i = 0; i < 2; ++i) {
    const CarmenLog log = ReadCarmenLog(paths[i]);
    ASSERT_EQ(log.true_poses.size(), run.robots[i].steps.size());
    EXPECT_DOUBLE_EQ(log.true_poses[0].true_pose.x, spec.robots[i].start.x);
    EXPECT_NEAR(log.true_poses.back().true_pose.y, run.robots[i].steps.back().true_pose.y, 1e-5);
  }
  EXPECT_EQ(SceneAgentIds(run), (std::vector<std::string>{"a", "b", "ann", "bob", "cart"}));
  const fs::path page = WriteSceneView(dir_, "scene", "test", spec.world, run);
  EXPECT_TRUE(fs::exists(page));
  const std::string frames = ReadFile((dir_ / "scene_frames.jsonl").string());
  EXPECT_THAT(frames, HasSubstr("\"cart\""));
  EXPECT_THAT(frames, HasSubstr("\"person\""));
}

}  // namespace
}  // namespace annloc::io
