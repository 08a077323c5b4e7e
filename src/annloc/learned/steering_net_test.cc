#include "annloc/learned/steering_net.h"

#include <gtest/gtest.h>

#include <cmath>

#include "annloc/common/error.h"
#include "annloc/nn/trainer.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/free_space.h"
#include "annloc/sim/simulator.h"
#include "annloc/sim/test_worlds.h"

namespace annloc {
namespace {

// West and east rooms joined by a door at (3, 2).
WorldSpec TwoRooms() {
  WorldSpec s = sim_testing::MakeArena(6.0, 4.0, false, true, 0.05);
  s.laser.beams = 120;
  return s;
}

int RoomIndex(const WorldSpec& s, const std::string& name) {
  for (size_t i = 0; i < s.world.rooms.size(); ++i) {
    if (s.world.rooms[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

TEST(SteeringTeacherTest, BearingsPointAlongTheShortestPath) {
  const WorldSpec s = TwoRooms();
  const SteeringTeacher t(s, {RoomIndex(s, "west"), RoomIndex(s, "east")}, SteeringOptions{});
  // In the west room on the door's line, facing the door (east): straight on.
  const auto ahead = t.Bearing({2.0, 2.0, 0.0}, 1);
  ASSERT_TRUE(ahead);
  EXPECT_NEAR(*ahead, 0.0, DegToRad(10.0));
  // Facing away from the door: behind.
  const auto back = t.Bearing({2.0, 2.0, kPi}, 1);
  ASSERT_TRUE(back);
  EXPECT_GT(std::abs(*back), DegToRad(170.0));
  // Facing north, the door to the east is on the right.
  const auto right = t.Bearing({2.0, 2.0, kPi / 2}, 1);
  ASSERT_TRUE(right);
  EXPECT_NEAR(*right, -kPi / 2, DegToRad(10.0));
  // Deep inside the goal room: no label.
  EXPECT_FALSE(t.Bearing({1.0, 2.0, 0.0}, 0));
  // Cost-to-go is at least the straight-line distance to the room.
  EXPECT_GE(t.PathCost({1.0, 1.0}, 1), 2.0 - 0.1);
  // The targets lie goal_depth_m inside the room.
  for (const CellIndex& c : t.target_cells(1)) {
    EXPECT_GE(
        s.world.rooms[RoomIndex(s, "east")].area.DistanceToBoundary(t.planner().CellCenter(c)),
        SteeringOptions{}.goal_depth_m - 1e-9);
  }
}

TEST(SteeringInputTest, PoolsSectorsShiftsAndAppendsGoal) {
  SteeringOptions o;
  o.sectors = 3;
  o.edges = false;
  std::vector<float> r = {8, 4, 2, 8, 8, 8};
  std::vector<float> out(5);
  EncodeSteeringInput(r, 8.0, 1, 2, o, out);
  EXPECT_FLOAT_EQ(out[0], 0.0f);   // min(8, 4) / 8 -> 0
  EXPECT_FLOAT_EQ(out[1], -0.5f);  // 2 / 8
  EXPECT_FLOAT_EQ(out[2], 1.0f);
  EXPECT_FLOAT_EQ(out[3], -1.0f);
  EXPECT_FLOAT_EQ(out[4], 1.0f);
  // Read from beam 1 on: sectors {4, 2}, {8, 8}, {8, 8}.
  EncodeSteeringInput(r, 8.0, 1, 2, o, out, 1);
  EXPECT_FLOAT_EQ(out[0], -0.5f);
  EXPECT_FLOAT_EQ(out[1], 1.0f);
  // Edges: the largest jump to the next beam per sector, 4 / max_range scaled.
  o.edges = true;
  std::vector<float> e(SteeringInputs(o, 2));
  ASSERT_EQ(e.size(), 8u);
  EncodeSteeringInput(r, 8.0, 0, 2, o, e);
  EXPECT_FLOAT_EQ(e[3], 2.0f * std::min(1.0f, 4.0f / 8.0f * 4.0f) - 1.0f);  // |4 - 8|
  EXPECT_FLOAT_EQ(e[4], 2.0f * std::min(1.0f, 6.0f / 8.0f * 4.0f) - 1.0f);  // |8 - 2|
  EXPECT_FLOAT_EQ(e[5], -1.0f);  // no jump: |8 - 8|, |8 - 8| (wrapping)
  EXPECT_FLOAT_EQ(e[6], 1.0f);   // goal 0
  EXPECT_FLOAT_EQ(e[7], -1.0f);
  o.edges = false;
  o.sectors = 4;
  EXPECT_THROW(EncodeSteeringInput(r, 8.0, 1, 2, o, out), InputError);
}

TEST(BearingCodingTest, EncodeDecodeRoundTripAndModes) {
  std::vector<float> p(16);
  for (double b = -3.1; b < 3.1; b += 0.17) {
    EncodeBearing(b, p);
    double sum = 0;
    for (float v : p) sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-6);
    EXPECT_NEAR(AngleDiff(DecodeBearing(p), b), 0.0, DegToRad(1.5)) << b;
  }
  // Two modes, ahead (stronger) and behind: the nearest to 'previous' wins
  // while it keeps at least min_ratio of the strongest mode's mass.
  std::fill(p.begin(), p.end(), 0.0f);
  p[0] = 0.55f;
  p[8] = 0.45f;
  EXPECT_NEAR(DecodeBearing(p), 0.0, 1e-9);
  EXPECT_NEAR(std::abs(DecodeBearingNear(p, 3.0, 0.5)), kPi, 1e-6);
  EXPECT_NEAR(DecodeBearingNear(p, 3.0, 0.9), 0.0, 1e-9);
}

TEST(BearingCommandTest, TurnsInPlaceBeyondTheThresholdAndSteersProportionally) {
  SteeringOptions o;
  const VelocityCommand behind = BearingCommand(DegToRad(120.0), o);
  EXPECT_EQ(behind.v, 0.0);
  EXPECT_EQ(behind.omega, o.max_omega);
  const VelocityCommand right = BearingCommand(DegToRad(-20.0), o);
  EXPECT_NEAR(right.v, o.max_speed * std::cos(DegToRad(20.0)), 1e-12);
  EXPECT_NEAR(right.omega, -o.heading_gain * DegToRad(20.0), 1e-12);
}

TEST(SafeCommandTest, VetoesMovesIntoObstaclesOnly) {
  SteeringOptions o;
  LaserScan scan;
  scan.angle_min = -kPi;
  scan.angle_increment = 2 * kPi / 360;
  scan.max_range = 8.0;
  scan.ranges.assign(360, 8.0f);  // nothing in view
  bool over = true;
  const VelocityCommand go{0.4, 0.0};
  EXPECT_EQ(SafeCommand(go, scan, {}, o, &over), go);
  EXPECT_FALSE(over);
  // A wall 0.35 m ahead (beams within +-40 degrees of the front).
  for (int i = 0; i < 360; ++i) {
    const double a = scan.angle_min + i * scan.angle_increment;
    if (std::abs(a) < DegToRad(40.0)) {
      scan.ranges[i] = static_cast<float>(0.35 / std::cos(a));
    }
  }
  const VelocityCommand c = SafeCommand(go, scan, {}, o, &over);
  EXPECT_TRUE(over);
  // What it does instead keeps the robot out of the wall over the horizon.
  const Pose2D end = IntegrateUnicycle({}, c, o.safety_horizon_s);
  EXPECT_LT(end.x, 0.35 - o.robot_radius);
  // Turning in place is always allowed.
  const VelocityCommand turn{0.0, 1.0};
  EXPECT_EQ(SafeCommand(turn, scan, {}, o, &over), turn);
  EXPECT_FALSE(over);
}

TEST(CanonicalShiftTest, FollowsTheScanWhenTheRobotTurns) {
  const WorldSpec s = TwoRooms();
  const Simulator sim(s);
  const Laser& laser = sim.laser();
  for (SteeringFrame f : {SteeringFrame::kHarmonic, SteeringFrame::kWalls}) {
    SteeringOptions o;
    o.frame = f;
    const Pose2D p{1.3, 1.1, 0.2};
    const LaserScan a = laser.Scan(sim.caster(), p, nullptr);
    const int sa = CanonicalShift(a.ranges, s.laser.max_range, o);
    for (int k : {7, 31, 60, 97}) {
      const LaserScan b =
          laser.Scan(sim.caster(), {p.x, p.y, p.theta + k * s.laser.angle_increment()}, nullptr);
      const int sb = CanonicalShift(b.ranges, s.laser.max_range, o);
      const int d = ((sa - sb - k) % 120 + 120) % 120;
      EXPECT_LE(std::min(d, 120 - d), 1) << SteeringFrameName(f) << " k " << k;
    }
  }
  SteeringOptions robot;
  robot.frame = SteeringFrame::kRobot;
  EXPECT_EQ(CanonicalShift(std::vector<float>(120, 3.0f), 8.0, robot), 0);
  EXPECT_THROW(SteeringFrameFromName("world"), InputError);
}

// A small network learns the teacher (map poses, then one DAgger round) and
// drives through the door to the other room without touching a wall.
TEST(SteeringControllerTest, TrainedNetworkReachesTheOtherRoom) {
  const WorldSpec s = TwoRooms();
  SteeringOptions o;
  o.sectors = 30;
  const SteeringTeacher t(s, {RoomIndex(s, "west"), RoomIndex(s, "east")}, o);
  const FreeSpace fs(s.world.grid);
  CollectionSpec cs;
  cs.pattern = "random";
  cs.random.count = 600;
  Rng rng(11);
  const Dataset d = ScanPoses(s, CollectionPoses(s.world, fs, s.robot.radius, cs, rng), true, 12);
  nn::TrainData td = BuildSteeringData(d, t, s.laser.max_range, o);
  EXPECT_GT(td.size(), 400u);
  EXPECT_EQ(td.num_inputs, SteeringInputs(o, 2));
  EXPECT_EQ(td.num_outputs, o.bins);
  ScanNetOptions no;
  no.hidden = {16};
  no.output_activation = nn::Activation::kSoftmax;
  no.trainer.max_epochs = 150;
  TrainedScanNet net = TrainScanNetwork(no, td, nullptr, "steering test");
  const Simulator sim(s);
  // One DAgger round: rows from the states the network visits.
  std::vector<Pose2D> starts;
  std::vector<int> goals;
  for (int i = 0; i < 8; ++i) {
    starts.push_back({0.8 + 0.2 * i, 1.0 + 0.25 * i, 0.7 * i});
    goals.push_back(1);
  }
  const nn::TrainData rows =
      CollectOnPolicyRows(net.network, t, sim, o, starts, goals, 30.0, 4, 13, 2);
  ASSERT_GT(rows.size(), 0u);
  EXPECT_EQ(rows.num_inputs, td.num_inputs);
  // Same seed, same rows.
  EXPECT_EQ(CollectOnPolicyRows(net.network, t, sim, o, starts, goals, 30.0, 4, 13, 1).outputs,
            rows.outputs);
  td.inputs.insert(td.inputs.end(), rows.inputs.begin(), rows.inputs.end());
  td.outputs.insert(td.outputs.end(), rows.outputs.begin(), rows.outputs.end());
  nn::TrainerOptions to = no.trainer;
  to.max_epochs = 60;
  nn::Trainer trainer(std::move(net.network), to);
  trainer.Train(td);
  const nn::Network trained = trainer.TakeNetwork();
  EXPECT_GT(BearingAccuracy(trained, td), 0.6);
  int reached = 0;
  const Pose2D tries[] = {{1.0, 1.0, 0.0}, {1.5, 3.0, kPi}, {0.8, 2.0, -kPi / 2}};
  for (const Pose2D& p : tries) {
    SteeringController c(trained, 1, 2, s.laser.max_range, o);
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
  EXPECT_THROW(SteeringController(trained, 2, 2, s.laser.max_range, o), InputError);
}

TEST(SteeringOptionsTest, BadValuesAreRejected) {
  SteeringOptions o;
  o.bins = 2;
  EXPECT_THROW(o.Validate(), InputError);
  o = {};
  o.smoothing = 1.0;
  EXPECT_THROW(o.Validate(), InputError);
  o = {};
  o.turn_in_place_deg = 0.0;
  EXPECT_THROW(o.Validate(), InputError);
}

}  // namespace
}  // namespace annloc
