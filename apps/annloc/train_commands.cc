// annloc train: a model a robot can carry (io/model_io.h,
// docs/model-format.md), trained on scans simulated in a map.
//
//   annloc train rooms -o models/rooms                       # built-in world
//   annloc train maps/b3.yaml --laser sick-lms-0.5deg -o models/b3
//   annloc train corridor.log.gz -o models/corridor          # map from the log
#include "apps/annloc/train_commands.h"

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/experiments/localize_run.h"
#include "annloc/io/model_io.h"
#include "annloc/io/world_file.h"
#include "annloc/learned/localization_model.h"
#include "apps/annloc/bag_commands.h"
#include "apps/annloc/commands.h"

namespace annloc::cli {

std::optional<LaserOptions> LaserFromArgs(const LaserArgs& a) {
  if (!a.preset.empty()) {
    Require(!a.beams && !a.fov_deg && !a.max_range,
            "--laser: give a preset or --beams/--fov-deg/--max-range, not both");
    return ModelLaserPreset(a.preset);
  }
  if (!a.beams && !a.fov_deg && !a.max_range) return std::nullopt;
  Require(a.beams && a.fov_deg && a.max_range,
          "--beams, --fov-deg and --max-range go together (or use --laser PRESET)");
  LaserOptions o;
  o.beams = *a.beams;
  o.fov = DegToRad(*a.fov_deg);
  o.max_range = *a.max_range;
  o.range_noise_stddev = 0.03;
  o.Validate();
  return o;
}

void AddLaserOptions(CLI::App* c, LaserArgs* a, bool preset_only) {
  std::string names;
  for (const std::string& n : ModelLaserPresetNames()) names += (names.empty() ? "" : "|") + n;
  c->add_option("--laser", a->preset, "laser preset: " + names);
  if (preset_only) return;
  c->add_option("--beams", a->beams, "laser beams (with --fov-deg and --max-range)")
      ->check(CLI::Range(2, 100000));
  c->add_option("--fov-deg", a->fov_deg, "laser field of view (deg, (0, 360])")
      ->check(CLI::Range(1e-3, 360.0));
  c->add_option("--max-range", a->max_range, "laser max range (m)")->check(CLI::PositiveNumber);
}

LocalizationModel TrainFromSource(const ModelSource& src, const TrainArgs& a) {
  ModelTrainingOptions o = a.quick ? ModelTrainingOptions::Quick() : ModelTrainingOptions();
  o.seed = a.seed;
  o.threads = a.threads;
  o.occlusion.probability = a.occlusion;
  return TrainModel(src.grid, src.laser, o, src.name);
}

namespace {

void RunTrain(const TrainArgs& a, const LaserArgs& laser_args) {
  const ModelSource src = IsBagPath(a.source)
                              ? ModelSourceFromLog(ReadLogOrBag(a.source, {}, a.bag), a.source,
                                                   LaserFromArgs(laser_args))
                              : LoadModelSource(a.source, LaserFromArgs(laser_args));
  log::Infof("train: %s: %d x %d map at %g m, laser %s, encoding %s", a.source.c_str(),
             src.grid.width(), src.grid.height(), src.grid.resolution(),
             DescribeLaserGeometry(src.laser).c_str(),
             std::string(ScanFeaturesName(EncodingForLaser(src.laser))).c_str());
  const LocalizationModel m = TrainFromSource(src, a);
  io::WriteModel(a.output, m, &src.grid);
  log::Infof("train: wrote %s (%zu + %zu members, %.1f s, map %s)", a.output.c_str(),
             m.members.size(), m.sequence_members.size(), m.provenance.wall_time_s,
             m.map.hash.c_str());
}

}  // namespace

void RegisterTrainCommands(CLI::App& app) {
  auto args = std::make_shared<TrainArgs>();
  auto laser = std::make_shared<LaserArgs>();
  CLI::App* c = app.add_subcommand(
      "train",
      "Train a localization model (ensembles, sequence vote, range-profile check) on scans "
      "simulated in a map; writes a model directory");
  c->add_option("source", args->source,
                "built-in world, world file, map_server YAML, CARMEN log or ROS bag (.bag; map "
                "built at its poses, laser from its scans)")
      ->required();
  c->add_option("-o,--output", args->output, "model directory")->required();
  AddLaserOptions(c, laser.get(), false);
  c->add_option("--seed", args->seed, "seed of the training")->capture_default_str();
  c->add_option("--threads", args->threads, "threads (the model does not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  c->add_flag("--quick", args->quick, "a small, fast training (tests, smoke runs)");
  c->add_option("--occlusion", args->occlusion,
                "share of training scans with simulated people in front of the laser, [0, 1]")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  AddBagReadOptions(c, &args->bag);
  c->callback([args, laser] { RunTrain(*args, *laser); });
}

}  // namespace annloc::cli
