#include "annloc/experiments/steering_net.h"

#include <gtest/gtest.h>

#include <cmath>

#include "annloc/common/error.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/free_space.h"
#include "annloc/sim/simulator.h"
#include "annloc/sim/test_worlds.h"

namespace annloc {
namespace {

// West and east rooms joined by a door at (3, 2).
WorldSpec TwoRooms() {
  WorldSpec s = sim_testing::MakeArena(6.0, 4.0, false, true, 0.05);
  s.laser.beams = 60;
  return s;
}

int RoomIndex(const WorldSpec& s, const std::string& name) {
  for (size_t i = 0; i < s.world.rooms.size(); ++i) {
    if (s.world.rooms[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

TEST(SteeringTeacherTest, ActionsPointAlongTheShortestPath) {
  const WorldSpec s = TwoRooms();
  const SteeringTeacher t(s, {RoomIndex(s, "west"), RoomIndex(s, "east")}, SteeringOptions{});
  // In the west room, facing the door (east, heading 0) with the door straight
  // ahead: forward toward the east room.
  EXPECT_EQ(t.Action({2.0, 2.0, 0.0}, 1), SteeringAction::kForward);
  // Facing away from the door: turn in place.
  const auto back = t.Action({2.0, 2.0, kPi}, 1);
  ASSERT_TRUE(back);
  EXPECT_TRUE(*back == SteeringAction::kTurnLeft || *back == SteeringAction::kTurnRight);
  // Facing north, the door to the east is on the right.
  EXPECT_EQ(t.Action({2.0, 2.0, kPi / 2}, 1), SteeringAction::kTurnRight);
  // Already in the goal room: no label.
  EXPECT_FALSE(t.Action({1.0, 2.0, 0.0}, 0));
  // Cost-to-go is at least the straight-line distance to the room.
  EXPECT_GE(t.PathCost({1.0, 1.0}, 1), 2.0 - 0.1);
}

TEST(SteeringInputTest, PoolsSectorsAndAppendsGoal) {
  SteeringOptions o;
  o.sectors = 3;
  std::vector<float> r = {8, 4, 2, 8, 8, 8};
  std::vector<float> out(5);
  EncodeSteeringInput(r, 8.0, 1, 2, o, out);
  EXPECT_FLOAT_EQ(out[0], 0.0f);   // min(8, 4) / 8 -> 0
  EXPECT_FLOAT_EQ(out[1], -0.5f);  // 2 / 8
  EXPECT_FLOAT_EQ(out[2], 1.0f);
  EXPECT_FLOAT_EQ(out[3], -1.0f);
  EXPECT_FLOAT_EQ(out[4], 1.0f);
  o.sectors = 4;
  EXPECT_THROW(EncodeSteeringInput(r, 8.0, 1, 2, o, out), InputError);
}

// A small network learns the teacher and drives through the door to the
// other room without touching a wall.
TEST(SteeringControllerTest, TrainedNetworkReachesTheOtherRoom) {
  const WorldSpec s = TwoRooms();
  SteeringOptions o;
  o.sectors = 30;
  const SteeringTeacher t(s, {RoomIndex(s, "west"), RoomIndex(s, "east")}, o);
  const FreeSpace fs(s.world.grid);
  CollectionSpec cs;
  cs.pattern = "random";
  cs.random.count = 500;
  Rng rng(11);
  const Dataset d = ScanPoses(s, CollectionPoses(s.world, fs, s.robot.radius, cs, rng), true, 12);
  const nn::TrainData td = BuildSteeringData(d, t, s.laser.max_range, o);
  EXPECT_GT(td.size(), 400u);
  ScanNetOptions no;
  no.hidden = {16};
  no.output_activation = nn::Activation::kSoftmax;
  no.trainer.max_epochs = 150;
  const TrainedScanNet net = TrainScanNetwork(no, td, nullptr, "steering test");
  const Simulator sim(s);
  int reached = 0;
  const Pose2D starts[] = {{1.0, 1.0, 0.0}, {1.5, 3.0, kPi}, {0.8, 2.0, -kPi / 2}};
  for (const Pose2D& p : starts) {
    SteeringController c(net.network, 1, 2, s.laser.max_range, o);
    const SimRun run = sim.Drive(c, p, 40.0, 3);
    EXPECT_EQ(run.collisions, 0);
    for (const RunStep& st : run.steps) {
      if (s.world.RoomAt(st.true_pose.translation()) == RoomIndex(s, "east")) {
        ++reached;
        break;
      }
    }
  }
  EXPECT_GE(reached, 2);
}

TEST(SteeringOptionsTest, BadValuesAreRejected) {
  SteeringOptions o;
  o.forward_deg = 60;  // above turn_deg
  EXPECT_THROW(o.Validate(), InputError);
  o = {};
  o.safety_sector_deg = 100;
  EXPECT_THROW(o.Validate(), InputError);
}

}  // namespace
}  // namespace annloc
