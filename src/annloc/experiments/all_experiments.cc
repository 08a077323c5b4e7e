// The list of built-in experiments. Adding one: define `void RegisterX()` in
// its .cc (calling RegisterExperiment), declare it here, call it below, and
// add the .cc to CMakeLists.txt. The order here is the order of
// `annloc experiment list` and of the reproduce report (the thesis' order).
#include <mutex>

#include "annloc/experiments/experiment.h"

namespace annloc {

// void RegisterRotation();   // e.g. defined in rotation.cc
void RegisterRotationExperiment();  // rotation_experiment.cc
void RegisterLineExperiment();      // line_experiment.cc
void RegisterSelection();           // selection_experiment.cc
void RegisterGrid();                // grid_experiment.cc: grid, adapt, kidnap
void RegisterLandmarks();           // landmarks_experiment.cc: landmarks, spiral, pathfinding
void RegisterCompare();             // compare_experiment.cc
void RegisterRealExperiment();      // real_experiment.cc
void RegisterCrowd();               // crowd_experiment.cc

void RegisterAllExperiments() {
  static std::once_flag once;
  std::call_once(once, [] {
    // RegisterRotation();
    RegisterRotationExperiment();
    RegisterLineExperiment();
    RegisterSelection();
    RegisterGrid();
    RegisterLandmarks();
    RegisterCompare();
    RegisterRealExperiment();
    RegisterCrowd();
  });
}

}  // namespace annloc
