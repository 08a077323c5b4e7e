#ifndef ANNLOC_APPS_ANNLOC_SCENE_DRIVE_H_
#define ANNLOC_APPS_ANNLOC_SCENE_DRIVE_H_

#include <cstdint>
#include <string>

#include "annloc/sim/simulator.h"
#include "annloc/sim/world_spec.h"

namespace annloc::cli {

// `annloc drive` on a world that declares robots: drives them all with its
// people for 'duration' s and writes one CARMEN log per robot beside
// 'output' (io::SceneLogPaths, times from 'log_start_time' s) and the replay
// page of every agent (<output stem>_view.html beside them).
void RunSceneDrive(const WorldSpec& spec, const std::string& output, double duration, uint64_t seed,
                   const SimulatorOptions& options, double log_start_time);

}  // namespace annloc::cli

#endif  // ANNLOC_APPS_ANNLOC_SCENE_DRIVE_H_
