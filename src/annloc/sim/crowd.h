#ifndef ANNLOC_SIM_CROWD_H_
#define ANNLOC_SIM_CROWD_H_

// People walking through a world: discs that every laser sees and the map
// does not hold.

#include <string>
#include <vector>

#include "Eigen/Core"
#include "annloc/common/random.h"
#include "annloc/sensor/discs.h"
#include "annloc/sim/free_space.h"

namespace annloc {

// One person. With waypoints the person walks the closed loop through them
// (start at the first) at 'speed'; without, a random walk from 'start': the
// heading diffuses as a Brownian motion and a step that would overlap a wall
// is refused and a new heading drawn, as a person turns away from a wall.
struct PersonOptions {
  // Name for messages and logs.
  std::string name = "person";
  // Body radius (m), (0, 1]. 0.25 m: shoulder half-width of an adult.
  double radius = 0.25;
  // Walking speed (m/s), [0, 3]. 1.2 m/s: typical indoor walking speed.
  double speed = 1.2;
  // Closed loop of map points (m); empty for a random walk.
  std::vector<Eigen::Vector2d> waypoints;
  // Start of a random walk (m, map frame); ignored with waypoints.
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  // Heading diffusion of the random walk (rad / sqrt(s)), [0, 10].
  double turn_stddev = 0.8;

  // Throws InputError naming the person and the bad field.
  void Validate() const;
};

// A set of people stepped in lockstep with the robots. Each person draws from
// its own stream DeriveSeed(seed, index), so adding a person does not change
// how the others walk. Same seed, same walks, byte for byte. 'free_space'
// must outlive the crowd.
class Crowd {
 public:
  // Throws InputError when a person's options are invalid, its start or a
  // waypoint overlaps a wall, or a leg of its loop leaves the free space.
  Crowd(const FreeSpace& free_space, std::vector<PersonOptions> people, uint64_t seed);

  // Advances every person by 'dt' seconds (> 0).
  void Step(double dt);

  size_t size() const { return people_.size(); }
  const std::vector<PersonOptions>& people() const { return people_; }
  // Current positions (m, map frame) and body discs, in input order.
  const std::vector<Eigen::Vector2d>& positions() const { return position_; }
  std::vector<Disc> Discs() const;

 private:
  void StepWalk(size_t i, double dt);
  void StepLoop(size_t i, double dt);

  const FreeSpace& free_space_;
  std::vector<PersonOptions> people_;
  std::vector<Eigen::Vector2d> position_;
  std::vector<double> heading_;
  std::vector<size_t> next_;
  std::vector<Rng> rng_;
};

}  // namespace annloc

#endif  // ANNLOC_SIM_CROWD_H_
