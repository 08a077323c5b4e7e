#include "apps/annloc/scene_drive.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "annloc/common/log.h"
#include "annloc/io/limits.h"
#include "annloc/io/world_entities.h"
#include "annloc/sim/scene.h"

namespace annloc::cli {

void RunSceneDrive(const WorldSpec& spec, const std::string& output, double duration, uint64_t seed,
                   const SimulatorOptions& options, double log_start_time) {
  {
    // As for one robot: poses and scan per step and robot, the log's text
    // in memory, the people's positions.
    double bytes = 0, steps = 0;
    for (const SceneRobot& r : spec.robots) {
      steps = std::ceil(duration / r.robot.dt);
      bytes += steps * (2 * (200.0 + 7.0 * r.laser.beams) + 4.0 * r.laser.beams);
    }
    bytes += steps * 16.0 * static_cast<double>(spec.people.size());
    char what[128];
    std::snprintf(what, sizeof(what), "--duration %g (%.3g steps, %zu robots, %zu people)",
                  duration, steps, spec.robots.size(), spec.people.size());
    io::CheckMemoryCost(what, bytes);
  }
  log::Infof("drive: world %s, %zu robots, %zu people, %.1f s, seed %llu", spec.source.c_str(),
             spec.robots.size(), spec.people.size(), duration,
             static_cast<unsigned long long>(seed));
  const MultiRun run = DriveScene(spec, spec.robots, spec.people, duration, seed, options);
  const std::vector<std::filesystem::path> logs = io::WriteSceneLogs(output, run, log_start_time);
  for (size_t i = 0; i < logs.size(); ++i) {
    const SimRun& r = run.robots[i];
    log::Infof("wrote %s (robot %s, %zu steps%s, %d collisions)", logs[i].c_str(),
               run.robot_names[i].c_str(), r.steps.size(), r.completed ? ", path completed" : "",
               r.collisions);
  }
  const std::filesystem::path out(output);
  std::string stem = out.filename().string();
  stem = stem.substr(0, stem.find('.'));
  if (stem.empty()) stem = "drive";
  const std::filesystem::path page =
      io::WriteSceneView(out.parent_path().empty() ? std::filesystem::path(".") : out.parent_path(),
                         stem + "_view", "drive on " + spec.world.name, spec.world, run);
  log::Infof("wrote %s", page.c_str());
}

}  // namespace annloc::cli
