// annloc collect | drive: scan datasets with the thesis' collection patterns,
// and simulated runs along named paths written as CARMEN logs.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/io/carmen.h"
#include "annloc/io/dataset_io.h"
#include "annloc/io/limits.h"
#include "annloc/io/output_guard.h"
#include "annloc/io/world_file.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/paths.h"
#include "annloc/sim/simulator.h"
#include "apps/annloc/commands.h"
#include "apps/annloc/scene_drive.h"

namespace annloc::cli {
namespace {

struct LaserArgs {
  std::string laser;
  std::optional<int> beams;
  std::optional<double> max_range;
  std::string noise = "on";
};

struct CollectArgs {
  std::string world;
  std::string pattern;
  std::vector<double> points;
  std::optional<int> headings;
  std::optional<double> spacing;
  std::optional<double> jitter;
  std::optional<int> count;
  std::optional<int> per_room;
  double margin = 0.0;
  LaserArgs laser;
  uint64_t seed = 1;
  std::string output;
  std::string fann;
  std::string target;
  bool plain = false;
};

struct DriveArgs {
  std::string world;
  std::string path;
  double duration = 60.0;
  uint64_t seed = 1;
  LaserArgs laser;
  bool steer_by_odometry = false;
  std::string output;
};

void AddLaserOptions(CLI::App* c, LaserArgs* a) {
  c->add_option("--laser", a->laser, "Laser preset replacing the world's laser: 360|sick|hokuyo")
      ->check(CLI::IsMember(LaserPresetNames()));
  c->add_option("--beams", a->beams, "Number of beams")->check(CLI::Range(1, 100000));
  c->add_option("--max-range", a->max_range, "Maximum range (m)")->check(CLI::PositiveNumber);
  c->add_option("--noise", a->noise, "Laser range noise and dropouts: on|off")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
}

WorldSpec LoadWithLaser(const std::string& world, const LaserArgs& a) {
  WorldSpec spec = io::LoadWorld(world);
  io::LaserOverrides ov;
  if (!a.laser.empty()) ov.preset = a.laser;
  ov.beams = a.beams;
  ov.max_range = a.max_range;
  spec.laser = io::ApplyLaserOverrides(spec.laser, ov);
  return spec;
}

// The default FANN target of each pattern (the thesis' experiments).
std::string DefaultTarget(const std::string& pattern) {
  if (pattern == "rotation") return "heading";
  if (pattern == "line") return "x";
  if (pattern == "grid") return "xy";
  if (pattern == "rooms") return "room";
  return "pose";
}

// Memory of one collected sample with 'beams' readings (bytes): the
// ranges as floats, the dataset text and the FANN text (up to ~10 bytes a
// reading each), and the pose and bookkeeping.
double SampleBytes(int beams) { return 160.0 + 24.0 * beams; }

// Checks the samples the flags ask for against the memory limit before any
// is collected, naming the flag that sets the count.
void CheckCollectCost(const CollectArgs& a, const WorldSpec& spec, const CollectionSpec& cs) {
  double samples = 0;
  std::string what;
  if (a.pattern == "random") {
    samples = cs.random.count;
    what = "--count " + std::to_string(cs.random.count);
  } else if (a.pattern == "grid") {
    const OccupancyGrid& g = spec.world.grid;
    const double w = g.width() * g.resolution(), h = g.height() * g.resolution();
    samples = (std::floor(w / cs.grid.spacing) + 1) * (std::floor(h / cs.grid.spacing) + 1) *
              cs.grid.headings;
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%g", cs.grid.spacing);
    what = std::string("--spacing ") + buf + " on a " + std::to_string(static_cast<int>(w)) +
           " x " + std::to_string(static_cast<int>(h)) + " m map";
  } else if (a.pattern == "rotation") {
    samples = static_cast<double>(std::max<size_t>(1, cs.rotation.points.size())) *
              cs.rotation.headings * cs.rotation.repeats;
    what = "--points x --headings";
  } else if (a.pattern == "line") {
    samples = static_cast<double>(cs.line.points) * cs.line.headings;
    what = "--points x --headings";
  } else if (a.pattern == "rooms") {
    samples = static_cast<double>(cs.rooms.per_room) * cs.rooms.headings *
              static_cast<double>(std::max<size_t>(1, spec.world.rooms.size()));
    what = "--per-room x --headings";
  }
  char count[64];
  std::snprintf(count, sizeof(count), " (%.3g samples of %d beams)", samples, spec.laser.beams);
  io::CheckMemoryCost(what + count, samples * SampleBytes(spec.laser.beams));
}

void RunCollect(const CollectArgs& a) {
  io::CheckOutputs({{"-o", a.output}, {"--fann", a.fann}}, {{"world", a.world}});
  const WorldSpec spec = LoadWithLaser(a.world, a.laser);
  CollectionSpec cs;
  cs.pattern = a.pattern;
  cs.margin = a.margin;
  cs.laser_noise = a.laser.noise == "on";
  if (a.headings) {
    cs.rotation.headings = cs.line.headings = cs.grid.headings = cs.rooms.headings = *a.headings;
  }
  if (!a.points.empty()) {
    if (a.pattern == "rotation") {
      Require(a.points.size() % 2 == 0,
              "--points: rotation takes X Y pairs (m), got an odd number of values");
      for (size_t i = 0; i < a.points.size(); i += 2) {
        cs.rotation.points.push_back({a.points[i], a.points[i + 1]});
      }
    } else if (a.pattern == "line") {
      Require(a.points.size() == 1 && a.points[0] >= 1 && a.points[0] == std::floor(a.points[0]) &&
                  a.points[0] <= 1e6,
              "--points: line takes one count >= 1");
      cs.line.points = static_cast<int>(a.points[0]);
    } else {
      throw InputError("--points applies to the rotation and line patterns only");
    }
  }
  if (a.spacing) {
    Require(a.pattern == "grid", "--spacing applies to the grid pattern only");
    cs.grid.spacing = *a.spacing;
  }
  if (a.jitter) {
    Require(a.pattern == "grid", "--jitter applies to the grid pattern only");
    cs.grid.jitter = *a.jitter;
  }
  if (a.count) {
    Require(a.pattern == "random", "--count applies to the random pattern only");
    cs.random.count = *a.count;
  }
  if (a.per_room) {
    Require(a.pattern == "rooms", "--per-room applies to the rooms pattern only");
    cs.rooms.per_room = *a.per_room;
  }
  CheckCollectCost(a, spec, cs);
  if (!a.fann.empty() && (a.target.empty() ? DefaultTarget(a.pattern) : a.target) == "room") {
    Require(!spec.world.rooms.empty(),
            "--target room: the world '" + spec.source + "' has no rooms to label");
  }
  log::Infof("collect: world %s, pattern %s, seed %llu", spec.source.c_str(), a.pattern.c_str(),
             static_cast<unsigned long long>(a.seed));
  const Dataset data = Collect(spec, cs, a.seed);
  io::WriteDataset(a.output, data, !a.plain);
  log::Infof("wrote %s (%zu samples, %d beams)", a.output.c_str(), data.size(),
             data.meta.laser.beams);
  if (!a.fann.empty()) {
    io::FannExportOptions fo;
    fo.target = io::ParseFannTarget(a.target.empty() ? DefaultTarget(a.pattern) : a.target);
    io::ExportFannData(a.fann, data, fo);
    log::Infof("wrote %s (target %s)", a.fann.c_str(), io::FannTargetName(fo.target).c_str());
  }
}

constexpr double kDriveLogStartTime = 1.6e9;

void RunDrive(const DriveArgs& a) {
  io::CheckOutputs({{"-o", a.output}}, {{"world", a.world}});
  const WorldSpec spec = LoadWithLaser(a.world, a.laser);
  if (!spec.robots.empty()) {
    SimulatorOptions so;
    so.laser_noise = a.laser.noise == "on";
    so.steer_by_odometry = a.steer_by_odometry;
    RunSceneDrive(spec, a.output, a.duration, a.seed, so, kDriveLogStartTime);
    return;
  }
  if (a.path.empty())
    throw InputError("drive: --path is required (world '" + a.world + "' declares no robots)");
  {
    // Every step keeps its poses and scan, and the log's text is built in
    // memory: ODOM + TRUEPOS (~200 bytes) and a laser line (~7 bytes a
    // reading) per step, held twice.
    RobotOptions ro = spec.robot;
    const double steps = std::ceil(a.duration / ro.dt);
    const double bytes = steps * (2 * (200.0 + 7.0 * spec.laser.beams) + 4.0 * spec.laser.beams);
    char what[96];
    std::snprintf(what, sizeof(what), "--duration %g (%.3g steps of %g s, %d beams)", a.duration,
                  steps, ro.dt, spec.laser.beams);
    io::CheckMemoryCost(what, bytes);
  }
  SimulatorOptions so;
  so.laser_noise = a.laser.noise == "on";
  so.steer_by_odometry = a.steer_by_odometry;
  log::Infof("drive: world %s, path %s, %.1f s, seed %llu", spec.source.c_str(), a.path.c_str(),
             a.duration, static_cast<unsigned long long>(a.seed));
  SimRun run = Drive(spec, a.path, a.duration, a.seed, {}, so);
  // CARMEN logs carry Unix times: the run starts at 1,600,000,000 s
  // (2020-09-13 12:26:40 UTC), fixed so that a seed gives the same bytes.
  for (RunStep& s : run.steps) s.time += kDriveLogStartTime;
  io::WriteCarmenLog(a.output, run);
  const RunStep& last = run.steps.back();
  log::Infof("wrote %s (%zu steps, %.1f s%s, %d collisions, final odometry error %.3f m)",
             a.output.c_str(), run.steps.size(), last.time - kDriveLogStartTime,
             run.completed ? ", path completed" : "", run.collisions,
             Distance(last.odom_pose, last.true_pose));
}

}  // namespace

void RegisterSimCommands(CLI::App& app) {
  auto collect = std::make_shared<CollectArgs>();
  CLI::App* c = app.add_subcommand(
      "collect", "Collect a dataset of laser scans with one of the thesis' patterns");
  c->add_option("world", collect->world, "Built-in world name, world .yaml or map_server .yaml")
      ->required();
  c->add_option("--pattern", collect->pattern, "Collection pattern")
      ->check(CLI::IsMember(CollectionPatternNames()))
      ->required();
  c->add_option("--points", collect->points,
                "rotation: X Y pairs (m) to scan at (default: the most open point); "
                "line: number of points on the line");
  c->add_option("--headings", collect->headings, "Headings per point (evenly spaced)")
      ->check(CLI::Range(1, 100000));
  c->add_option("--spacing", collect->spacing, "grid: lattice spacing (m)")
      ->check(CLI::PositiveNumber);
  c->add_option("--jitter", collect->jitter, "grid: uniform position jitter (+- m)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--count", collect->count, "random: number of poses")
      ->check(CLI::Range(1, 100000000));
  c->add_option("--per-room", collect->per_room, "rooms: points per room")
      ->check(CLI::Range(1, 100000000));
  c->add_option("--margin", collect->margin,
                "Extra clearance from walls beyond the robot radius (m)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  AddLaserOptions(c, &collect->laser);
  c->add_option("--seed", collect->seed, "Random seed (poses and laser noise)")
      ->check(SeedCheck())
      ->capture_default_str();
  c->add_option("-o,--output", collect->output, "Output dataset (gzipped annloc-dataset text)")
      ->required();
  c->add_flag("--plain", collect->plain, "Write the dataset uncompressed");
  c->add_option("--fann", collect->fann, "Also write FANN training data (.data)");
  c->add_option("--target", collect->target,
                "FANN target: heading|sincos|x|xy|pose|room (default by pattern: rotation "
                "heading, line x, grid xy, rooms room, random pose)")
      ->check(CLI::IsMember({"heading", "sincos", "x", "xy", "pose", "room"}));
  c->callback([collect] { RunCollect(*collect); });

  auto drive = std::make_shared<DriveArgs>();
  CLI::App* d = app.add_subcommand(
      "drive",
      "Drive a named path in a world and write the run as a CARMEN log (a world with "
      "robots: one log per robot and a view page of every robot and person)");
  d->add_option("world", drive->world, "Built-in world name, world .yaml or map_server .yaml")
      ->required();
  d->add_option("--path", drive->path,
                "Path laid out over the world's free space (required unless the world "
                "declares its robots)")
      ->check(CLI::IsMember(PathNames()));
  d->add_option("--duration", drive->duration,
                "Simulated time (s); the run also ends when the path is done")
      ->check(CLI::Range(0.1, 1e7))
      ->capture_default_str();
  d->add_option("--seed", drive->seed, "Random seed (odometry and laser noise)")
      ->check(SeedCheck())
      ->capture_default_str();
  AddLaserOptions(d, &drive->laser);
  d->add_flag("--steer-by-odometry", drive->steer_by_odometry,
              "Steer by the drifting odometry instead of the true pose");
  d->add_option("-o,--output", drive->output, "Output CARMEN log (.gz: gzip-compressed)")
      ->required();
  d->callback([drive] { RunDrive(*drive); });
}

}  // namespace annloc::cli
