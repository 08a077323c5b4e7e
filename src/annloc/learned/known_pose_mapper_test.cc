#include "annloc/learned/known_pose_mapper.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/io/carmen.h"
#include "annloc/io/posed_scans.h"
#include "annloc/sim/simulator.h"
#include "annloc/sim/test_worlds.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

using ::testing::HasSubstr;

PosedScan OneBeam(double x, double y, double theta, float range, double max_range = 8.0) {
  PosedScan s;
  s.robot_pose = {x, y, theta};
  s.scan.angle_min = 0.0;
  s.scan.angle_increment = 0.0;
  s.scan.max_range = max_range;
  s.scan.min_range = 0.0;
  s.scan.ranges = {range};
  return s;
}

// One beam along +x from (0, 0) (a cell centre: margin 0.55 m, 0.1 m cells)
// hitting at 1.0 m: the ten cells it crosses are free, the end cell
// occupied, everything else unknown.
TEST(KnownPoseMapperTest, OneBeamFreesCrossedCellsAndMarksTheHit) {
  KnownPoseMapperOptions o;
  o.resolution = 0.1;
  o.margin_m = 0.55;
  const KnownPoseMap m = BuildKnownPoseMap({OneBeam(0.0, 0.0, 0.0, 1.0f)}, o);
  EXPECT_EQ(m.scans, 1u);
  EXPECT_EQ(m.beams, 1u);
  EXPECT_EQ(m.hits, 1u);
  const OccupancyGrid& g = m.grid;
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(g.state(g.WorldToCell({0.1 * i, 0.0})), CellState::kFree) << i;
  }
  EXPECT_EQ(g.state(g.WorldToCell({1.0, 0.0})), CellState::kOccupied);
  EXPECT_EQ(g.state(g.WorldToCell({1.1, 0.0})), CellState::kUnknown);
  EXPECT_EQ(g.state(g.WorldToCell({0.0, 0.1})), CellState::kUnknown);
  EXPECT_EQ(g.CountState(CellState::kFree), 10);
  EXPECT_EQ(g.CountState(CellState::kOccupied), 1);
}

// A no-return beam clears free space up to no_return_free_m and leaves no
// hit; a return beyond max_range is cut there, also without a hit. From a
// cell centre, 0.5 m of beam touches 6 cells of 0.1 m (half, 4, half).
TEST(KnownPoseMapperTest, NoReturnAndLongBeamsLeaveNoHit) {
  KnownPoseMapperOptions o;
  o.resolution = 0.1;
  o.margin_m = 0.55;
  o.no_return_free_m = 0.5;
  KnownPoseMap m = BuildKnownPoseMap({OneBeam(0.0, 0.0, 0.0, 8.0f)}, o);
  EXPECT_EQ(m.hits, 0u);
  EXPECT_EQ(m.grid.CountState(CellState::kOccupied), 0);
  EXPECT_EQ(m.grid.CountState(CellState::kFree), 6);
  o.no_return_free_m = 0.0;
  o.max_range = 0.3;
  m = BuildKnownPoseMap({OneBeam(0.0, 0.0, 0.0, 2.0f)}, o);
  EXPECT_EQ(m.hits, 0u);
  EXPECT_EQ(m.grid.CountState(CellState::kFree), 4);
}

// Repeated evidence is clamped: after many hits, a few pass-throughs do
// not flip the cell to free, and the log-odds stay within the bounds.
TEST(KnownPoseMapperTest, LogOddsAreClamped) {
  KnownPoseMapperOptions o;
  o.resolution = 0.1;
  o.margin_m = 0.55;
  std::vector<PosedScan> scans(20, OneBeam(0.0, 0.0, 0.0, 1.0f));
  const KnownPoseMap m = BuildKnownPoseMap(scans, o);
  for (float v : m.log_odds) {
    EXPECT_GE(v, o.log_odds_min);
    EXPECT_LE(v, o.log_odds_max);
  }
  const CellIndex hit = m.grid.WorldToCell({1.0, 0.0});
  EXPECT_FLOAT_EQ(m.log_odds[m.grid.Linear(hit)], static_cast<float>(o.log_odds_max));
}

TEST(KnownPoseMapperTest, BadOptionsAndInputsThrow) {
  KnownPoseMapperOptions o;
  o.resolution = 0.0;
  EXPECT_THROW(BuildKnownPoseMap({OneBeam(0, 0, 0, 1.0f)}, o), InputError);
  try {
    BuildKnownPoseMap({}, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no scans"));
  }
  o = {};
  o.max_cells = 100;
  EXPECT_THROW(BuildKnownPoseMap({OneBeam(0, 0, 0, 1.0f)}, o), InputError);
}

// A log with no laser message, and a malformed one, give clear errors
// naming the log (and the line).
TEST(KnownPoseMapperTest, BadLogsGiveClearErrors) {
  const io::CarmenLog no_scans =
      io::ParseCarmenLog("ODOM 0 0 0 0 0 0 1.0 host 1.0\n", "odom-only.log");
  try {
    io::PosedScansFromCarmen(no_scans, "odom-only.log");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("odom-only.log: no front laser scans"));
  }
  try {
    io::ParseCarmenLog("FLASER 3 1.0 2.0 0 0 0 0 0 0 1.0 host 1.0\n", "short.log");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("short.log:1"));
  }
  // TRUEPOS requested but absent.
  const io::CarmenLog flaser =
      io::ParseCarmenLog("FLASER 3 1.0 2.0 3.0 0 0 0 0 0 0 1.0 host 1.0\n", "flaser.log");
  EXPECT_EQ(io::PosedScansFromCarmen(flaser, "flaser.log").size(), 1u);
  try {
    io::PosedScansFromCarmen(flaser, "flaser.log", io::MapPoseSource::kTruePos);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("flaser.log:1: laser line has no TRUEPOS"));
  }
}

// End to end: drive a loop in a built-in test world (walls, a box and a
// disc), write the run as a CARMEN log, read it back and map it at the true
// poses (TRUEPOS). The map must reproduce the world: at least 97 % of the
// cells it knows agree with the world, 90 % of its occupied cells lie within
// one cell of a world wall, and 90 % of the wall surface the robot saw is
// occupied within one cell. (Laser noise 1 cm at 5 cm cells.)
TEST(KnownPoseMapperTest, SimulatedLogReproducesTheWorldsWalls) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, /*items=*/true);
  SimulatorOptions sim;
  sim.scan_every = 5;
  const SimRun run = Drive(spec, "loop", 60.0, /*seed=*/7, {}, sim);
  const std::filesystem::path log = std::filesystem::temp_directory_path() /
                                    ("real_mapper_test_" + std::to_string(::getpid()) + ".log.gz");
  io::WriteCarmenLog(log, run);
  const io::CarmenLog read = io::ReadCarmenLog(log);
  std::filesystem::remove(log);
  const std::vector<PosedScan> scans = io::PosedScansFromCarmen(read, log.string());
  ASSERT_GE(scans.size(), 20u);
  const KnownPoseMap m = BuildKnownPoseMap(scans, {});
  const MapAgreement a = CompareMaps(m.grid, spec.world.grid, 1);
  RecordProperty("known_agreement", std::to_string(a.known_agreement));
  RecordProperty("wall_recall", std::to_string(a.wall_recall));
  std::printf("agreement %.4f over %zu cells, precision %.4f, wall recall %.4f over %zu\n",
              a.known_agreement, a.known_cells, a.occupied_precision, a.wall_recall, a.wall_cells);
  EXPECT_GT(a.known_cells, 10000u);
  EXPECT_GE(a.known_agreement, 0.97);
  EXPECT_GE(a.occupied_precision, 0.90);
  EXPECT_GT(a.wall_cells, 200u);
  EXPECT_GE(a.wall_recall, 0.90);
  // The odometry poses of the laser lines (not the truth) give a worse map.
  const KnownPoseMap odo =
      BuildKnownPoseMap(io::PosedScansFromCarmen(read, "x", io::MapPoseSource::kLaserPose), {});
  EXPECT_LT(CompareMaps(odo.grid, spec.world.grid, 1).occupied_precision, a.occupied_precision);
}

}  // namespace
}  // namespace annloc
