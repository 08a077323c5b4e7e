#ifndef ANNLOC_IO_WORLD_ENTITIES_H_
#define ANNLOC_IO_WORLD_ENTITIES_H_

// The files of a multi-robot run (sim/multi_simulator.h): one CARMEN log per
// robot, each with its own truth, and one replay page with every robot and
// person. The robots and people themselves are read from the world file
// (io/world_file.h, keys 'robots', 'people', 'movables').

#include <filesystem>
#include <string>
#include <vector>

#include "annloc/sim/multi_simulator.h"
#include "annloc/world/world.h"

namespace annloc::io {

// The log of each robot of 'run' for the output 'output': the robot's name
// inserted before the extension ("run.log" -> "run.scout.log", "run.log.gz"
// -> "run.scout.log.gz", "run" -> "run.scout"). Names are made file-safe:
// characters outside [A-Za-z0-9_-] become '_'.
std::vector<std::filesystem::path> SceneLogPaths(const std::filesystem::path& output,
                                                 const MultiRun& run);

// Writes each robot's log (WriteCarmenLog, atomically) with 'time_offset'
// (s) added to every time; returns the paths (SceneLogPaths).
std::vector<std::filesystem::path> WriteSceneLogs(const std::filesystem::path& output,
                                                  const MultiRun& run, double time_offset);

// The agent ids of the run's replay page: robots, then people, each name
// made an id ([A-Za-z0-9_-]+) and suffixed "-N" (N = its index) when taken.
std::vector<std::string> SceneAgentIds(const MultiRun& run);

// Writes the replay page of 'run' (io/run_view.h, files D/S_frames.jsonl,
// D/S_map.png, D/S.html): every robot with its truth, odometry and scan,
// every person (and movable item) with its truth, one frame per step (thinned
// by RunViewOptions::max_frames). A robot that stopped recording stays at
// its last pose. Returns the page's path.
std::filesystem::path WriteSceneView(const std::filesystem::path& dir, const std::string& stem,
                                     const std::string& title, const World& world,
                                     const MultiRun& run);

}  // namespace annloc::io

#endif  // ANNLOC_IO_WORLD_ENTITIES_H_
