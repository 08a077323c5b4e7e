// annloc map LOG -o OUT.yaml: an occupancy grid from a CARMEN log's scans at
// known poses (experiments/known_pose_mapper.h), written as a ROS
// map_server map (OUT.yaml + OUT.pgm) and a figure of the map with the
// trajectory (OUT.png).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/io/carmen.h"
#include "annloc/io/image.h"
#include "annloc/io/limits.h"
#include "annloc/io/map_server.h"
#include "annloc/io/output_guard.h"
#include "annloc/io/posed_scans.h"
#include "annloc/learned/known_pose_mapper.h"
#include "apps/annloc/commands.h"

namespace annloc::cli {
namespace {

struct MapArgs {
  std::string log;
  std::string output;
  double resolution = 0.05;
  std::optional<double> max_range;
  double no_return_free = 0.0;
  std::string poses = "auto";
  bool skip_bad_lines = false;
};

void RunMap(const MapArgs& a) {
  Require(a.output.size() > 5 && a.output.substr(a.output.size() - 5) == ".yaml",
          "-o: the output must be a map_server .yaml path, got '" + a.output + "'");
  std::filesystem::path pgm(a.output), png(a.output);
  pgm.replace_extension(".pgm");
  png.replace_extension(".png");
  io::CheckOutputs({{"-o", a.output}, {"-o (image)", pgm}, {"-o (figure)", png}}, {{"log", a.log}});
  io::CarmenReadOptions ro;
  ro.skip_bad_lines = a.skip_bad_lines;
  const io::CarmenLog log = io::ReadCarmenLog(a.log, ro);
  const std::string warnings = io::CarmenWarnings(log);
  if (!warnings.empty()) log::Infof("map: %s: %s", a.log.c_str(), warnings.c_str());
  const io::MapPoseSource source = a.poses == "laser"     ? io::MapPoseSource::kLaserPose
                                   : a.poses == "truepos" ? io::MapPoseSource::kTruePos
                                                          : io::MapPoseSource::kAuto;
  const std::vector<PosedScan> scans = io::PosedScansFromCarmen(log, a.log, source);
  KnownPoseMapperOptions o;
  o.resolution = a.resolution;
  o.max_range = a.max_range.value_or(0.0);
  o.no_return_free_m = a.no_return_free;
  // Per cell: the grid (2 bytes), log-odds and marks (5), the PGM (1) and
  // the figure (3 at scale 1).
  o.max_cells = std::min<long long>(o.max_cells, static_cast<long long>(io::MemoryLimit() / 11));
  const KnownPoseMap map = BuildKnownPoseMap(scans, o);
  // The figure first: it is the output most likely to be refused (too
  // large), and nothing is written before every output can be.
  const io::RgbImage figure = io::RenderMapWithTrajectory(map.grid, Trajectory(scans));
  io::WriteMapServer(a.output, map.grid);
  io::WritePng(png.string(), figure);
  log::Infof(
      "map: %zu scans, %zu beams (%zu hits) -> %d x %d cells at %g m; %d occupied, %d free; wrote "
      "%s, %s, %s",
      map.scans, map.beams, map.hits, map.grid.width(), map.grid.height(), map.grid.resolution(),
      map.grid.CountState(CellState::kOccupied), map.grid.CountState(CellState::kFree),
      a.output.c_str(), pgm.c_str(), png.c_str());
}

}  // namespace

void RegisterMapCommands(CLI::App& app) {
  auto args = std::make_shared<MapArgs>();
  CLI::App* c =
      app.add_subcommand("map",
                         "Build an occupancy grid from a CARMEN log's scans at known poses "
                         "(log-odds, Thrun et al. ch. 9); writes OUT.yaml + OUT.pgm + OUT.png");
  c->add_option("log", args->log, "CARMEN log (plain or .gz)")->required();
  c->add_option("-o,--output", args->output, "Output map_server YAML (OUT.yaml)")->required();
  c->add_option("--resolution", args->resolution, "Cell size (m), [0.005, 2]")
      ->check(CLI::Range(0.005, 2.0))
      ->capture_default_str();
  c->add_option("--max-range", args->max_range,
                "Usable range (m): longer returns are cut there and leave no hit "
                "(default: the log's no-return value)")
      ->check(CLI::PositiveNumber);
  c->add_option("--no-return-free", args->no_return_free,
                "Free space cleared along no-return beams (m, 0 = none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c->add_option("--poses", args->poses,
                "Pose of each scan: auto (TRUEPOS if the log has them, else the laser "
                "line's pose), laser, truepos")
      ->check(CLI::IsMember({"auto", "laser", "truepos"}))
      ->capture_default_str();
  c->add_flag("--skip-bad-lines", args->skip_bad_lines,
              "Skip malformed log lines (counted) instead of failing");
  c->callback([args] { RunMap(*args); });
}

}  // namespace annloc::cli
