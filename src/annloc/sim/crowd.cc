#include "annloc/sim/crowd.h"

#include <cmath>

#include "annloc/common/error.h"
#include "annloc/geometry/pose2d.h"

namespace annloc {

void PersonOptions::Validate() const {
  const std::string who = "person '" + name + "': ";
  Require(std::isfinite(radius) && radius > 0 && radius <= 1, who + "'radius' must be in (0, 1] m");
  Require(std::isfinite(speed) && speed >= 0 && speed <= 3, who + "'speed' must be in [0, 3] m/s");
  Require(std::isfinite(turn_stddev) && turn_stddev >= 0 && turn_stddev <= 10,
          who + "'turn_stddev' must be in [0, 10] rad/sqrt(s)");
  Require(waypoints.size() != 1, who + "a loop needs at least two waypoints");
  for (const auto& w : waypoints) {
    Require(w.allFinite(), who + "a waypoint is not finite");
  }
  Require(start.allFinite(), who + "'start' is not finite");
}

Crowd::Crowd(const FreeSpace& free_space, std::vector<PersonOptions> people, uint64_t seed)
    : free_space_(free_space), people_(std::move(people)) {
  for (size_t i = 0; i < people_.size(); ++i) {
    const PersonOptions& p = people_[i];
    p.Validate();
    const std::string who = "person '" + p.name + "': ";
    const Eigen::Vector2d start = p.waypoints.empty() ? p.start : p.waypoints.front();
    Require(free_space_.DiscIsFree(start, p.radius),
            who + "starts inside a wall or off the map at (" + std::to_string(start.x()) + ", " +
                std::to_string(start.y()) + ")");
    for (size_t k = 0; k < p.waypoints.size(); ++k) {
      const Eigen::Vector2d& a = p.waypoints[k];
      const Eigen::Vector2d& b = p.waypoints[(k + 1) % p.waypoints.size()];
      Require(free_space_.SegmentIsClear(a, b, p.radius),
              who + "the leg from waypoint " + std::to_string(k) + " to " +
                  std::to_string((k + 1) % p.waypoints.size()) + " leaves the free space");
    }
    position_.push_back(start);
    rng_.emplace_back(DeriveSeed(seed, i));
    heading_.push_back(Uniform(rng_.back(), -kPi, kPi));
    next_.push_back(p.waypoints.size() > 1 ? 1 : 0);
  }
}

void Crowd::Step(double dt) {
  Require(std::isfinite(dt) && dt > 0, "crowd: the step must be > 0 s");
  for (size_t i = 0; i < people_.size(); ++i) {
    if (people_[i].waypoints.empty()) {
      StepWalk(i, dt);
    } else {
      StepLoop(i, dt);
    }
  }
}

void Crowd::StepLoop(size_t i, double dt) {
  const PersonOptions& p = people_[i];
  double left = p.speed * dt;
  // Walk along the loop, passing as many waypoints as the step reaches.
  for (int guard = 0; left > 0 && guard < static_cast<int>(p.waypoints.size()) + 1; ++guard) {
    const Eigen::Vector2d to = p.waypoints[next_[i]] - position_[i];
    const double d = to.norm();
    if (d > left) {
      position_[i] += to * (left / d);
      heading_[i] = std::atan2(to.y(), to.x());
      return;
    }
    position_[i] = p.waypoints[next_[i]];
    left -= d;
    next_[i] = (next_[i] + 1) % p.waypoints.size();
  }
}

void Crowd::StepWalk(size_t i, double dt) {
  const PersonOptions& p = people_[i];
  Rng& rng = rng_[i];
  heading_[i] = NormalizeAngle(heading_[i] + Gaussian(rng, 0.0, p.turn_stddev * std::sqrt(dt)));
  const double step = p.speed * dt;
  // A blocked step turns the person to a new random heading; it stays put
  // this step when none of a few tries is free (a dead end).
  for (int attempt = 0; attempt < 8; ++attempt) {
    const Eigen::Vector2d next =
        position_[i] + step * Eigen::Vector2d(std::cos(heading_[i]), std::sin(heading_[i]));
    if (free_space_.DiscIsFree(next, p.radius)) {
      position_[i] = next;
      return;
    }
    heading_[i] = Uniform(rng, -kPi, kPi);
  }
}

std::vector<Disc> Crowd::Discs() const {
  std::vector<Disc> out;
  out.reserve(people_.size());
  for (size_t i = 0; i < people_.size(); ++i) out.push_back({position_[i], people_[i].radius});
  return out;
}

}  // namespace annloc
