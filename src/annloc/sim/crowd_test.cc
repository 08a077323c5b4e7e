#include "annloc/sim/crowd.h"

#include <cmath>

#include "annloc/common/error.h"
#include "annloc/sim/test_worlds.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

class CrowdTest : public ::testing::Test {
 protected:
  CrowdTest() : spec_(sim_testing::MakeArena(10.0, 8.0)), free_(spec_.world.grid) {}
  WorldSpec spec_;
  FreeSpace free_;
};

TEST_F(CrowdTest, ALoopIsWalkedAtItsSpeed) {
  // A 4 m x 2 m rectangle, perimeter 12 m, at 1 m/s.
  PersonOptions p;
  p.speed = 1.0;
  p.waypoints = {{3, 3}, {7, 3}, {7, 5}, {3, 5}};
  Crowd crowd(free_, {p}, 1);
  for (int k = 0; k < 50; ++k) crowd.Step(0.1);  // 5 m: 4 m along y = 3, then 1 m up
  EXPECT_NEAR(crowd.positions()[0].x(), 7.0, 1e-9);
  EXPECT_NEAR(crowd.positions()[0].y(), 4.0, 1e-9);
  for (int k = 0; k < 70; ++k) crowd.Step(0.1);  // 12 m in all: back at the start
  EXPECT_NEAR(crowd.positions()[0].x(), 3.0, 1e-9);
  EXPECT_NEAR(crowd.positions()[0].y(), 3.0, 1e-9);
}

TEST_F(CrowdTest, RandomWalksStayInTheFreeSpaceAndAreReproducible) {
  std::vector<PersonOptions> people(3);
  people[0].start = {2, 2};
  people[1].start = {5, 4};
  people[2].start = {8, 6};
  Crowd a(free_, people, 9);
  Crowd b(free_, people, 9);
  // A fourth person does not change how the first three walk.
  std::vector<PersonOptions> more = people;
  more.emplace_back();
  more.back().start = {5, 2};
  Crowd c(free_, more, 9);
  double walked = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2d before = a.positions()[1];
    a.Step(0.1);
    b.Step(0.1);
    c.Step(0.1);
    walked += (a.positions()[1] - before).norm();
    for (size_t i = 0; i < 3; ++i) {
      ASSERT_TRUE(free_.DiscIsFree(a.positions()[i], people[i].radius)) << "step " << k;
      ASSERT_EQ(a.positions()[i], b.positions()[i]);
      ASSERT_EQ(a.positions()[i], c.positions()[i]);
    }
  }
  // 200 s at 1.2 m/s, less the refused steps at the walls.
  EXPECT_GT(walked, 0.8 * 240.0);
  EXPECT_LE(walked, 240.0 + 1e-6);
}

TEST_F(CrowdTest, BadPeopleAreRefusedByName) {
  PersonOptions wall;
  wall.name = "alice";
  wall.start = {0.02, 4};  // inside the border wall
  try {
    Crowd crowd(free_, {wall}, 1);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("person 'alice'"), std::string::npos) << e.what();
  }
  PersonOptions leg;
  leg.name = "bob";
  leg.waypoints = {{3, 3}, {12, 3}};  // the second waypoint is off the map
  EXPECT_THROW(Crowd(free_, {leg}, 1), InputError);
  PersonOptions fast;
  fast.speed = 5;
  EXPECT_THROW(Crowd(free_, {fast}, 1), InputError);
}

}  // namespace
}  // namespace annloc
