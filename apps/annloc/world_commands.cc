// annloc world list | world render | scan: the built-in worlds, pictures of
// them, and single simulated laser scans.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/common/random.h"
#include "annloc/io/carmen.h"
#include "annloc/io/image.h"
#include "annloc/io/limits.h"
#include "annloc/io/output_guard.h"
#include "annloc/io/world_file.h"
#include "annloc/sensor/laser.h"
#include "annloc/sensor/ray_caster.h"
#include "apps/annloc/commands.h"
#include "nlohmann/json.hpp"

namespace annloc::cli {
namespace {

struct RenderArgs {
  std::string world;
  std::string output;
  std::string log;
  int scale = 1;
  bool no_rooms = false;
  bool no_labels = false;
};

struct ScanArgs {
  std::string world;
  std::vector<double> pose;
  std::string noise = "on";
  std::string laser;
  std::optional<int> beams;
  std::optional<double> max_range;
  uint64_t seed = 1;
  bool json = false;
};

void RunWorldList() {
  std::printf("%-14s %-13s %-6s %5s %5s  %s\n", "name", "size (m)", "cell", "items", "rooms",
              "laser");
  for (const std::string& name : io::BuiltinWorldNames()) {
    const WorldSpec spec = io::LoadWorld(name);
    const OccupancyGrid& g = spec.world.grid;
    const Eigen::Vector2d size = g.size_m();
    char dims[32];
    std::snprintf(dims, sizeof(dims), "%.1f x %.1f", size.x(), size.y());
    std::printf("%-14s %-13s %-6.3g %5zu %5zu  %d beams over %.0f deg, %g m\n", name.c_str(), dims,
                g.resolution(), spec.world.items.size(), spec.world.RoomNames().size(),
                spec.laser.beams, RadToDeg(spec.laser.fov), spec.laser.max_range);
  }
}

void RunWorldRender(const RenderArgs& a) {
  io::CheckOutputs({{"-o", a.output}}, {{"world", a.world}, {"--log", a.log}});
  const WorldSpec spec = io::LoadWorld(a.world);
  io::CheckMemoryCost("--scale " + std::to_string(a.scale),
                      3.0 * spec.world.grid.width() * spec.world.grid.height() * a.scale * a.scale);
  io::RenderOptions o;
  o.scale = a.scale;
  o.draw_rooms = !a.no_rooms;
  o.label_rooms = !a.no_labels;
  if (!a.log.empty()) {
    io::CarmenReadOptions ro;
    ro.skip_bad_lines = true;
    const io::CarmenLog log = io::ReadCarmenLog(a.log, ro);
    o.trajectories = io::CarmenTrajectories(log);
    Require(!o.trajectories.empty(),
            a.log + ": no poses to draw (no TRUEPOS, ODOM or laser lines with poses)");
    o.draw_legend = true;
    o.line_width = a.scale >= 3 ? 2 : 1;
    const OccupancyGrid& g = spec.world.grid;
    for (const io::Polyline& line : o.trajectories) {
      size_t outside = 0;
      for (const Eigen::Vector2d& p : line.points) outside += !g.Contains(g.WorldToCell(p));
      log::Infof("%s: %zu %s poses%s", a.log.c_str(), line.points.size(), line.label.c_str(),
                 outside == 0 ? ""
                              : (", " + std::to_string(outside) +
                                 " outside the map (is the log in this map's frame?)")
                                    .c_str());
    }
    const std::string warnings = io::CarmenWarnings(log);
    if (!warnings.empty()) log::Infof("%s: %s", a.log.c_str(), warnings.c_str());
  }
  const io::RgbImage img = io::RenderWorld(spec.world, o);
  io::WritePng(a.output, img);
  log::Infof("wrote %s (%d x %d px)", a.output.c_str(), img.width(), img.height());
}

// A pose must be finite and lie in a free cell of the map.
void CheckPose(const WorldSpec& spec, const Pose2D& pose) {
  Require(pose.IsFinite(), "--pose: x, y and theta must be finite numbers");
  const OccupancyGrid& g = spec.world.grid;
  const CellIndex c = g.WorldToCell(pose.translation());
  char where[96];
  std::snprintf(where, sizeof(where), "--pose: (%g, %g)", pose.x, pose.y);
  Require(g.Contains(c),
          std::string(where) + " is outside the map of world '" + spec.world.name + "'");
  Require(g.IsFree(c),
          std::string(where) + " is not in free space (" +
              (g.state(c) == CellState::kOccupied ? "inside a wall or item" : "unknown cell") +
              ")");
}

void RunScan(const ScanArgs& a) {
  WorldSpec spec = io::LoadWorld(a.world);
  Require(a.noise == "on" || a.noise == "off", "--noise must be 'on' or 'off'");
  io::LaserOverrides ov;
  if (!a.laser.empty()) ov.preset = a.laser;
  ov.beams = a.beams;
  ov.max_range = a.max_range;
  const LaserOptions laser_options = io::ApplyLaserOverrides(spec.laser, ov);
  const Pose2D pose{a.pose.at(0), a.pose.at(1), a.pose.at(2)};
  CheckPose(spec, pose);
  const RayCaster caster(spec.world.grid);
  const Laser laser(laser_options);
  Rng rng(a.seed);
  const LaserScan scan = laser.Scan(caster, pose, a.noise == "on" ? &rng : nullptr);
  if (a.json) {
    // Key order as documented; ranges rounded to the micrometre so that the
    // float -> double conversion prints no noise digits.
    nlohmann::ordered_json j;
    j["pose"] = {pose.x, pose.y, pose.theta};
    std::vector<double> angles(scan.size()), ranges(scan.size());
    for (size_t i = 0; i < scan.size(); ++i) {
      angles[i] = scan.BeamAngle(i);
      ranges[i] = std::round(static_cast<double>(scan.ranges[i]) * 1e6) / 1e6;
    }
    j["angles"] = angles;
    j["ranges"] = ranges;
    std::cout << j.dump() << "\n";
    return;
  }
  std::printf("# world %s, pose %g %g %g, %zu beams, max range %g m, noise %s, seed %llu\n",
              spec.world.name.c_str(), pose.x, pose.y, pose.theta, scan.size(), scan.max_range,
              a.noise.c_str(), static_cast<unsigned long long>(a.seed));
  std::printf("%6s %12s %10s\n", "beam", "angle_deg", "range_m");
  for (size_t i = 0; i < scan.size(); ++i) {
    std::printf("%6zu %12.3f %10.4f%s\n", i, RadToDeg(scan.BeamAngle(i)), scan.ranges[i],
                scan.ranges[i] >= scan.max_range ? "  (no return)" : "");
  }
}

}  // namespace

void RegisterWorldCommands(CLI::App& app) {
  CLI::App* world = app.add_subcommand("world", "List and render the worlds");
  world->require_subcommand(1);

  world->add_subcommand("list", "List the built-in worlds")->callback([] { RunWorldList(); });

  auto render = std::make_shared<RenderArgs>();
  CLI::App* r =
      world->add_subcommand("render",
                            "Draw a world to a PNG: free white, walls black, unknown grey, items "
                            "tinted, rooms coloured and labelled");
  r->add_option("world", render->world, "Built-in world name, world .yaml or map_server .yaml")
      ->required();
  r->add_option("-o,--output", render->output, "Output PNG file")->required();
  r->add_option("--log", render->log,
                "CARMEN log (plain or .gz) whose trajectories to draw: truth (TRUEPOS, green), "
                "odometry (ODOM, else the laser lines' odometry, red), and the laser lines' "
                "poses (blue) when they differ from the odometry, with a legend");
  r->add_option("--scale", render->scale, "Pixels per map cell")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  r->add_flag("--no-rooms", render->no_rooms, "Do not colour or outline the rooms");
  r->add_flag("--no-labels", render->no_labels, "Do not write the room names");
  r->callback([render] { RunWorldRender(*render); });

  auto scan = std::make_shared<ScanArgs>();
  CLI::App* s = app.add_subcommand(
      "scan", "Simulate one laser scan from a pose (prints a table, or JSON with --json)");
  s->add_option("world", scan->world, "Built-in world name, world .yaml or map_server .yaml")
      ->required();
  s->add_option("--pose", scan->pose, "Robot pose X Y THETA (m, m, rad; map frame)")
      ->expected(3)
      ->allow_extra_args(false)
      ->required();
  s->add_option("--noise", scan->noise, "Range noise and dropouts of the world's laser: on|off")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  s->add_option("--laser", scan->laser, "Laser preset replacing the world's laser: 360|sick|hokuyo")
      ->check(CLI::IsMember(LaserPresetNames()));
  s->add_option("--beams", scan->beams, "Number of beams")->check(CLI::Range(1, 100000));
  s->add_option("--max-range", scan->max_range, "Maximum range (m)")->check(CLI::PositiveNumber);
  s->add_option("--seed", scan->seed, "Seed of the noise generator")
      ->check(SeedCheck())
      ->capture_default_str();
  s->add_flag("--json", scan->json,
              "Print {\"pose\":[x,y,theta],\"angles\":[...],\"ranges\":[...]} "
              "(angles in the sensor frame, rad)");
  s->callback([scan] { RunScan(*scan); });
}

}  // namespace annloc::cli
