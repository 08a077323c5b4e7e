#include "annloc/sim/scene.h"

#include <algorithm>
#include <cmath>

#include "annloc/common/error.h"

namespace annloc {

// Declared in world_spec.h.
void SceneRobot::Validate() const {
  const std::string who = "robot '" + name + "': ";
  Require(laps >= 1 && laps <= 10000, who + "'laps' must be in [1, 10000]");
  Require(turns >= 1 && turns <= 10000, who + "'turns' must be in [1, 10000]");
  const std::vector<std::string> patterns = ScenePatternNames();
  if (path.empty()) {
    Require(std::find(patterns.begin(), patterns.end(), pattern) != patterns.end(),
            who + "unknown pattern '" + pattern + "' (valid: spiral, rotate, stand)");
  }
  for (const auto& p : path) Require(p.allFinite(), who + "a path point is not finite");
  try {
    robot.Validate();
    laser.Validate();
  } catch (const InputError& e) {
    throw InputError(who + e.what());
  }
}

std::vector<std::string> ScenePatternNames() { return {"spiral", "rotate", "stand"}; }

namespace {

// Stays where it is, never done: a parked robot.
class StandController : public Controller {
 public:
  VelocityCommand Update(const ControllerInput&) override { return {}; }
  bool done() const override { return false; }
  std::string name() const override { return "stand"; }
};

}  // namespace

std::unique_ptr<Controller> MakeSceneController(const SceneRobot& robot) {
  robot.Validate();
  if (!robot.path.empty()) {
    std::vector<Waypoint> w;
    for (int lap = 0; lap < robot.laps; ++lap) {
      for (const auto& p : robot.path) w.push_back({p, 0.0});
    }
    return std::make_unique<WaypointFollower>(std::move(w));
  }
  if (robot.pattern == "rotate") {
    return std::make_unique<WaypointFollower>(std::vector<Waypoint>{
        {robot.start.translation(), 2.0 * kPi * static_cast<double>(robot.turns)}});
  }
  if (robot.pattern == "stand") return std::make_unique<StandController>();
  SpiralOptions so;
  so.robot_radius = robot.robot.radius;
  return std::make_unique<SpiralController>(so);
}

MultiRun DriveScene(const WorldSpec& spec, const std::vector<SceneRobot>& robots,
                    const std::vector<PersonOptions>& people, double duration, uint64_t seed,
                    const SimulatorOptions& options, int threads) {
  std::vector<std::unique_ptr<Controller>> controllers;
  std::vector<RobotAgent> agents;
  for (const SceneRobot& r : robots) {
    controllers.push_back(MakeSceneController(r));
    agents.push_back({r.name, r.robot, r.laser, r.start, controllers.back().get()});
  }
  const MultiSimulator sim(spec, options);
  return sim.Drive(agents, people, duration, seed, threads);
}

std::vector<PersonOptions> RandomPeople(const FreeSpace& free_space, int count, double radius,
                                        double speed,
                                        const std::vector<Eigen::Vector2d>& keep_clear,
                                        double apart, Rng& rng) {
  Require(count >= 0, "people: the count must be >= 0");
  std::vector<PersonOptions> out;
  std::vector<Eigen::Vector2d> taken = keep_clear;
  const OccupancyGrid& g = free_space.grid();
  for (int i = 0; i < count; ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < 10000 && !placed; ++attempt) {
      const CellIndex c{static_cast<int>(UniformIndex(rng, static_cast<uint64_t>(g.width()))),
                        static_cast<int>(UniformIndex(rng, static_cast<uint64_t>(g.height())))};
      if (free_space.Clearance(c) < radius + 0.1) continue;
      const Eigen::Vector2d p = g.CellCenter(c);
      bool ok = true;
      for (const auto& q : taken) ok = ok && (p - q).norm() >= apart;
      if (!ok) continue;
      PersonOptions person;
      person.name = "person" + std::to_string(i);
      person.radius = radius;
      person.speed = speed;
      person.start = p;
      out.push_back(person);
      taken.push_back(p);
      placed = true;
    }
    Require(placed, "people: no free place left for person " + std::to_string(i) + " of " +
                        std::to_string(count));
  }
  return out;
}

}  // namespace annloc
