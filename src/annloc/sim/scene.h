#ifndef ANNLOC_SIM_SCENE_H_
#define ANNLOC_SIM_SCENE_H_

// The robots a world file declares, and how to drive them with its people
// in one multi-robot run (MultiSimulator).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "annloc/geometry/pose2d.h"
#include "annloc/sensor/laser.h"
#include "annloc/sim/controller.h"
#include "annloc/sim/crowd.h"
#include "annloc/sim/multi_simulator.h"
#include "annloc/sim/robot_options.h"
#include "annloc/sim/world_spec.h"

namespace annloc {

// Names accepted as SceneRobot::pattern.
std::vector<std::string> ScenePatternNames();

// The controller that drives 'robot' (see SceneRobot).
std::unique_ptr<Controller> MakeSceneController(const SceneRobot& robot);

// Drives every robot of 'robots' with 'people' for 'duration' s (> 0) in
// 'spec' (MultiSimulator::Drive, same seed same run, whatever 'threads').
MultiRun DriveScene(const WorldSpec& spec, const std::vector<SceneRobot>& robots,
                    const std::vector<PersonOptions>& people, double duration, uint64_t seed,
                    const SimulatorOptions& options = {}, int threads = 1);

// People placed at random: 'count' random walkers of the given radius (m)
// and speed (m/s), each start drawn uniformly over the free cells whose
// clearance is at least radius + 0.1 m and at least 'apart' (m) from every
// point of 'keep_clear' and from the people placed before it. Draws from
// 'rng' only. Throws InputError when 10000 draws in a row find no place.
std::vector<PersonOptions> RandomPeople(const FreeSpace& free_space, int count, double radius,
                                        double speed,
                                        const std::vector<Eigen::Vector2d>& keep_clear,
                                        double apart, Rng& rng);

}  // namespace annloc

#endif  // ANNLOC_SIM_SCENE_H_
