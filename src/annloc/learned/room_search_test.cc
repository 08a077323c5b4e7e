#include "annloc/learned/room_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/io/world_file.h"
#include "annloc/sim/simulator.h"
#include "annloc/sim/test_worlds.h"

namespace annloc {
namespace {

// The test arena's rooms: "west" (x < 5.05 m) and "east", a wall at x = 5 -
// 5.1 m with a 1 m door gap around y = 4 m. The most open point of the west
// room is on y = 4 where the clearance to the outer wall (x = 0.1 m) equals
// the distance to the gap's edges (5, 4 +- 0.5): x - 0.1 = sqrt((5 - x)^2 +
// 0.25), x = 2.58 m.
TEST(RoomAnchorTest, IsTheRoomsMostOpenPoint) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, false, true);
  const Eigen::Vector2d west = RoomAnchor(spec.world, 0);
  EXPECT_NEAR(west.x(), 2.58, 0.1);
  EXPECT_NEAR(west.y(), 4.0, 0.1);
  EXPECT_EQ(spec.world.RoomAt(west), 0);
  const Eigen::Vector2d east = RoomAnchor(spec.world, 1);
  EXPECT_EQ(spec.world.RoomAt(east), 1);
  EXPECT_NEAR(east.y(), 4.0, 0.1);
}

TEST(RoomTourTest, StartsInTheFirstRoomAndEndsInTheLast) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, false, true);
  Pose2D start;
  const std::vector<Waypoint> tour = RoomTour(spec, &start);
  const Eigen::Vector2d west = RoomAnchor(spec.world, 0), east = RoomAnchor(spec.world, 1);
  EXPECT_DOUBLE_EQ(start.x, west.x());
  EXPECT_DOUBLE_EQ(start.y, west.y());
  ASSERT_FALSE(tour.empty());
  EXPECT_LT((tour.back().position - east).norm(), 1e-9);
  // Through the door: the tour's legs cross the middle wall (x = 5 - 5.1
  // m) only in its gap (|y - 4| < 0.5 m).
  int crossings = 0;
  Eigen::Vector2d prev(start.x, start.y);
  for (const Waypoint& w : tour) {
    const Eigen::Vector2d p = w.position;
    if ((prev.x() < 5.05) != (p.x() < 5.05)) {
      ++crossings;
      const double y = prev.y() + (p.y() - prev.y()) * (5.05 - prev.x()) / (p.x() - prev.x());
      EXPECT_LT(std::abs(y - 4.0), 0.5);
    }
    prev = p;
  }
  EXPECT_EQ(crossings, 1);
}

TEST(PathWaypointsTest, EveryFourthPointAndTheLast) {
  Plan plan;
  for (int i = 0; i < 10; ++i) plan.path.push_back({0.1 * i, 0.0});
  const std::vector<Waypoint> w = PathWaypoints(plan);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_DOUBLE_EQ(w[0].position.x(), 0.4);
  EXPECT_DOUBLE_EQ(w[1].position.x(), 0.8);
  EXPECT_DOUBLE_EQ(w[2].position.x(), 0.9);
  EXPECT_TRUE(PathWaypoints(Plan{}).empty());
}

// A straight drive at y = 4 m from x = 1 to 9 m, 1 m per second: it enters
// the east room (room 1) at x = 6 m, 5 s and 5 m after the start.
TEST(ScoreRoomRunTest, SucceedsAtTheFirstStepInsideTheGoalRoom) {
  const WorldSpec spec = sim_testing::MakeArena(10.0, 8.0, false, true);
  SimRun run;
  for (int i = 0; i < 9; ++i) {
    RunStep s;
    s.time = i;
    s.true_pose = {1.0 + i, 4.0, 0.0};
    run.steps.push_back(s);
  }
  run.collisions = 2;
  RoomRunOutcome o;
  ScoreRoomRun(spec, 1, run, 2.0, 10.0, &o);
  EXPECT_TRUE(o.success);
  EXPECT_DOUBLE_EQ(o.time_s, 7.0);  // 2 s offset + 5 s
  EXPECT_DOUBLE_EQ(o.length_m, 5.0);
  EXPECT_EQ(o.collisions, 2);
  EXPECT_EQ(o.trace.size(), 6u);
  // Too late: the entry at 7 s is past a 6 s limit, the whole run counts.
  RoomRunOutcome late;
  ScoreRoomRun(spec, 1, run, 2.0, 6.0, &late);
  EXPECT_FALSE(late.success);
  EXPECT_DOUBLE_EQ(late.time_s, 10.0);
  EXPECT_DOUBLE_EQ(late.length_m, 8.0);
  EXPECT_EQ(late.trace.size(), 9u);
}

// The search controller stops once one room has been named K times in a row
// and never hits a wall on the way.
TEST(LandmarkSearchControllerTest, RecognisesTheStartRoom) {
  const WorldSpec spec = io::LoadWorld("rooms");
  RoomTrainingSettings s;
  s.per_room = 120;
  s.headings = 1;
  s.test_per_room = 5;
  s.test_headings = 1;
  s.classifier.network.hidden = {16};
  s.classifier.network.trainer.max_epochs = 100;
  s.classifier.unknown_threshold = 0.6;
  const TrainedRooms t = TrainRoomClassifier(spec, s, 9);
  SpiralOptions so;
  so.robot_radius = spec.robot.radius;
  LandmarkSearchController c(t.classifier, so, 4);
  SimulatorOptions simo;
  simo.steer_by_odometry = true;
  const Simulator sim(spec, simo);
  const Eigen::Vector2d lab = RoomAnchor(spec.world, 0);  // the lab
  const SimRun run = sim.Drive(c, {lab.x(), lab.y(), 0.3}, 60.0, 2);
  EXPECT_EQ(run.collisions, 0);
  ASSERT_TRUE(c.recognised().has_value());
  EXPECT_EQ(t.classifier.room_names()[*c.recognised()], "lab");
  EXPECT_TRUE(run.completed);
  // The last four answers name the lab with enough confidence.
  ASSERT_GE(c.observations().size(), 4u);
  for (size_t i = c.observations().size() - 4; i < c.observations().size(); ++i) {
    EXPECT_FALSE(c.observations()[i].result.unknown);
    EXPECT_EQ(c.observations()[i].result.room, *c.recognised());
  }
  EXPECT_THROW(LandmarkSearchController(t.classifier, so, 0), InputError);
}

// With a classifier that never reaches the threshold, the controller keeps
// spiralling (and avoiding walls) until its time is up.
TEST(LandmarkSearchControllerTest, KeepsSearchingWhileUnsure) {
  const WorldSpec spec = io::LoadWorld("rooms");
  RoomTrainingSettings s;
  s.per_room = 30;
  s.test_per_room = 5;
  s.test_headings = 1;
  s.classifier.network.hidden = {8};
  s.classifier.network.trainer.max_epochs = 20;
  s.classifier.unknown_threshold = 1.0;  // never sure
  const TrainedRooms t = TrainRoomClassifier(spec, s, 9);
  SpiralOptions so;
  so.robot_radius = spec.robot.radius;
  so.duration = 30.0;
  LandmarkSearchController c(t.classifier, so, 3);
  SimulatorOptions simo;
  simo.steer_by_odometry = true;
  const Simulator sim(spec, simo);
  const SimRun run = sim.Drive(c, {10.0, 2.5, 0.0}, 40.0, 4);  // in the lounge
  EXPECT_FALSE(c.recognised().has_value());
  EXPECT_EQ(run.collisions, 0);
  double dist = 0.0;
  for (size_t k = 1; k < run.steps.size(); ++k) {
    dist +=
        (run.steps[k].true_pose.translation() - run.steps[k - 1].true_pose.translation()).norm();
  }
  EXPECT_GT(dist, 3.0);  // it did drive
  EXPECT_NEAR(run.steps.back().time, 30.0, 0.2);
}

}  // namespace
}  // namespace annloc
