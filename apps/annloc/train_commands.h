#ifndef ANNLOC_APPS_ANNLOC_TRAIN_COMMANDS_H_
#define ANNLOC_APPS_ANNLOC_TRAIN_COMMANDS_H_

// What `annloc train` shares with `localize` / `replay` (which train a
// model as `train` would when a method needs one and none is given).

#include <cstdint>
#include <optional>
#include <string>

#include "CLI/CLI.hpp"
#include "annloc/experiments/localize_run.h"
#include "annloc/learned/localization_model.h"
#include "apps/annloc/bag_commands.h"

namespace annloc::cli {

struct LaserArgs {
  std::string preset;  // ModelLaserPreset name
  std::optional<int> beams;
  std::optional<double> fov_deg;
  std::optional<double> max_range;
};

struct TrainArgs {
  std::string source;
  std::string output;
  uint64_t seed = 1;
  int threads = 2;
  bool quick = false;
  double occlusion = ModelTrainingOptions{}.occlusion.probability;  // share of occluded scans
  BagReadArgs bag;  // a .bag source: its topics and frames
};

// --laser PRESET and, unless 'preset_only', --beams --fov-deg --max-range.
void AddLaserOptions(CLI::App* c, LaserArgs* a, bool preset_only);
// The laser they give (nullopt: none given). InputError for a partial set.
std::optional<LaserOptions> LaserFromArgs(const LaserArgs& a);
// TrainModel with the product's options (quick, seed and threads from 'a').
LocalizationModel TrainFromSource(const ModelSource& src, const TrainArgs& a);

}  // namespace annloc::cli

#endif  // ANNLOC_APPS_ANNLOC_TRAIN_COMMANDS_H_
