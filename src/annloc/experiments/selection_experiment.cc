#include "annloc/experiments/selection_experiment.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <set>
#include <sstream>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "annloc/io/fann_data_io.h"
#include "annloc/io/world_file.h"
#include "annloc/learned/scan_net.h"
#include "annloc/sim/collection.h"

namespace annloc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The rotation problems' point (m): off the arena's centre (so that the
// vacant arena's view does not repeat every 90 degrees), clear of the items
// of arena-items, and not on a 5 cm cell boundary.
constexpr double kRotationX = 3.53, kRotationY = 5.47;

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, ',')) {
    const auto b = item.find_first_not_of(" \t");
    const auto e = item.find_last_not_of(" \t");
    if (b != std::string::npos) out.push_back(item.substr(b, e - b + 1));
  }
  return out;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// A list key that may also be written as "a,b,c" (e.g. from --set key=a,b).
std::vector<std::string> GetList(ConfigReader& cfg, const YAML::Node& node, const std::string& key,
                                 const std::vector<std::string>& def) {
  if (node && node.IsMap() && node[key] && node[key].IsScalar()) {
    return SplitList(cfg.Get(key, ""));
  }
  return cfg.Get(key, def);
}

WorldSpec LoadWithBeams(const std::string& world, int beams) {
  WorldSpec spec = io::LoadWorld(world);
  spec.laser.beams = beams;
  spec.laser.fov = 2 * kPi;
  spec.laser.Validate();
  return spec;
}

SelectionProblem RotationProblem(const std::string& name, const std::string& world,
                                 const SelectionProblemSizes& sizes, uint64_t seed) {
  const WorldSpec spec = LoadWithBeams(world, sizes.beams);
  CollectionSpec c;
  c.pattern = "rotation";
  c.rotation.points = {Eigen::Vector2d(kRotationX, kRotationY)};
  c.rotation.headings = sizes.rotation_headings;
  const Dataset d = Collect(spec, c, seed);
  TargetSpec targets;
  targets.heading = HeadingEncoding::kSinCos;
  const ScanNetCodec codec = ScanNetCodec::ForDataset(d.meta, targets);
  const HoldoutSplit split = SplitEveryKth(d, 4, 3, SplitGroup::kPose);
  SelectionProblem p;
  p.name = name;
  p.train = BuildTrainData(d, codec, split.train);
  p.test = BuildTrainData(d, codec, split.test);
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "heading (sin, cos) in '%s' at (%.2f, %.2f) m: %d headings, %d beams; "
                "every 4th heading is test",
                world.c_str(), kRotationX, kRotationY, sizes.rotation_headings, sizes.beams);
  p.description = buf;
  return p;
}

SelectionProblem LineProblem(const SelectionProblemSizes& sizes, uint64_t seed) {
  const WorldSpec spec = LoadWithBeams("arena", sizes.beams);
  CollectionSpec c;
  c.pattern = "line";
  c.line.points = sizes.line_points;
  c.line.headings = sizes.line_headings;
  const Dataset d = Collect(spec, c, seed);
  TargetSpec targets;
  targets.x = true;
  const ScanNetCodec codec = ScanNetCodec::ForDataset(d.meta, targets);
  const HoldoutSplit split = SplitEveryKth(d, 4, 3, SplitGroup::kPosition);
  SelectionProblem p;
  p.name = "line";
  p.train = BuildTrainData(d, codec, split.train);
  p.test = BuildTrainData(d, codec, split.test);
  p.description =
      "x position (scaled to [-1, 1]) in 'arena' on the line through the most "
      "open point: " +
      std::to_string(sizes.line_points) + " points x " + std::to_string(sizes.line_headings) +
      " headings, " + std::to_string(sizes.beams) + " beams; every 4th point is test";
  return p;
}

const std::vector<std::string>& QuickActivations() {
  static const std::vector<std::string> kList = {
      "LINEAR",        "SIGMOID", "SIGMOID_SYMMETRIC", "GAUSSIAN", "ELLIOT_SYMMETRIC",
      "SIN_SYMMETRIC", "RELU"};
  return kList;
}

}  // namespace

std::vector<std::string> SelectionProblemNames() {
  return {"rotation-vacant", "rotation-items", "line"};
}

std::vector<SelectionProblem> BuildSelectionProblems(const std::vector<std::string>& names,
                                                     const SelectionProblemSizes& sizes,
                                                     uint64_t seed) {
  Require(sizes.beams >= 1 && sizes.beams <= 3600, "selection: beams must be in [1, 3600]");
  Require(sizes.rotation_headings >= 4 && sizes.rotation_headings <= 100000,
          "selection: rotation_headings must be in [4, 100000]");
  Require(sizes.line_points >= 4 && sizes.line_points <= 100000,
          "selection: line_points must be in [4, 100000]");
  Require(sizes.line_headings >= 1 && sizes.line_headings <= 3600,
          "selection: line_headings must be in [1, 3600]");
  const std::vector<std::string> valid = SelectionProblemNames();
  std::vector<SelectionProblem> out;
  std::set<std::string> seen;
  for (const std::string& n : names) {
    const auto it = std::find(valid.begin(), valid.end(), n);
    Require(it != valid.end(),
            "selection: unknown problem '" + n + "' (valid: " + Join(valid) + ")");
    if (!seen.insert(n).second) continue;
    // Each problem's noise comes from its own stream, whatever the list order.
    const uint64_t s = DeriveSeed(seed, 1000 + (it - valid.begin()));
    if (n == "rotation-vacant") out.push_back(RotationProblem(n, "arena", sizes, s));
    if (n == "rotation-items") out.push_back(RotationProblem(n, "arena-items", sizes, s));
    if (n == "line") out.push_back(LineProblem(sizes, s));
  }
  return out;
}

SelectionProblem SelectionProblemFromFannData(const fs::path& path) {
  const nn::TrainData all = io::ReadFannData(path);
  Require(all.size() >= 4, path.string() +
                               ": selection needs at least 4 rows (every 4th "
                               "row is the test set)");
  SelectionProblem p;
  std::string name;
  for (char c : path.stem().string()) {
    const char l = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    name += (std::isalnum(static_cast<unsigned char>(l)) || l == '-' || l == '_') ? l : '-';
  }
  if (name.empty()) name = "data";
  p.name = name.substr(0, 64);
  for (size_t i = 0; i < all.size(); ++i) {
    (i % 4 == 3 ? p.test : p.train).Add(all.input(i), all.output(i));
  }
  // The file name only: the description is part of plan.json, which must be
  // identical for shards that read the same data from different paths.
  p.description = "FANN data '" + path.filename().string() + "': " + std::to_string(all.size()) +
                  " rows, every 4th is test";
  return p;
}

ExperimentResult RunSelectionExperiment(const ExperimentContext& ctx) {
  ConfigReader cfg = ctx.Config();
  const YAML::Node& node = ctx.config;
  const std::vector<std::string> data = GetList(cfg, node, "data", {});
  const std::vector<std::string> problem_names = GetList(
      cfg, node, "problems", data.empty() ? SelectionProblemNames() : std::vector<std::string>{});
  const std::vector<std::string> method_names = GetList(cfg, node, "methods", {"all"});
  const std::vector<std::string> act_names = GetList(
      cfg, node, "activations", ctx.quick ? QuickActivations() : std::vector<std::string>{"all"});
  SelectionOptions opt;
  opt.epochs = cfg.Get("epochs", ctx.quick ? 200 : 2000, 1, 1000000);
  opt.seeds = cfg.Get("seeds", ctx.quick ? 1 : 3, 1, 1000);
  opt.hidden_neurons = cfg.Get("hidden", 16, 1, 10000);
  opt.seed = ctx.seed;
  const std::string shard = cfg.Get("shard", "1/1");
  const std::vector<std::string> merge = GetList(cfg, node, "merge", {});
  const long max_cells = cfg.Get<int64_t>("max_cells", -1, -1, 1000000000);
  SelectionProblemSizes sizes;
  if (ctx.quick) {
    sizes.rotation_headings = 72;
    sizes.line_points = 16;
    sizes.line_headings = 4;
  }
  sizes.beams = cfg.Get("beams", sizes.beams, 1, 3600);
  sizes.rotation_headings = cfg.Get("rotation_headings", sizes.rotation_headings, 4, 100000);
  sizes.line_points = cfg.Get("line_points", sizes.line_points, 4, 100000);
  sizes.line_headings = cfg.Get("line_headings", sizes.line_headings, 1, 3600);
  cfg.Finish();

  ExperimentResult r;
  r.config_used = cfg.Effective();
  SelectionSummary s;
  SelectionRunOptions run;
  ParseShard(shard, &run.shard_index, &run.shard_count);
  const auto start = std::chrono::steady_clock::now();
  if (!merge.empty()) {
    std::vector<fs::path> dirs(merge.begin(), merge.end());
    s = MergeSelection(dirs, ctx.out_dir);
    r.notes.push_back("Merged from " + Join(merge) + "; no cell was trained.");
  } else {
    opt.methods = ParseSelectionMethods(method_names);
    const ActivationChoice act = ParseSelectionActivations(act_names);
    opt.hidden_activations = act.hidden;
    opt.output_activations = act.output;
    std::vector<SelectionProblem> problems = BuildSelectionProblems(problem_names, sizes, ctx.seed);
    std::set<std::string> names;
    for (const auto& p : problems) names.insert(p.name);
    for (const std::string& d : data) {
      SelectionProblem p = SelectionProblemFromFannData(d);
      const std::string base = p.name;
      for (int k = 2; names.count(p.name); ++k) p.name = base + "-" + std::to_string(k);
      names.insert(p.name);
      problems.push_back(std::move(p));
    }
    const SelectionPlan plan = MakeSelectionPlan(problems, opt, act.skipped);
    run.threads = ctx.threads;
    run.max_cells = max_cells;
    s = RunSelection(plan, problems, run, ctx.out_dir);
    r.notes.push_back(
        "Every cell trains an inputs-" + std::to_string(opt.hidden_neurons) +
        "-outputs network (steepness 0.5, weights U[-0.1, 0.1], FANN's TANH error "
        "function and default parameters) for " +
        std::to_string(opt.epochs) + " epochs from " + std::to_string(opt.seeds) +
        " seeds; seed k initialises every cell's weights alike (common random numbers). "
        "Grid 1 fixes SIGMOID_SYMMETRIC in both layers; grid 2 uses RPROP.");
    r.notes.push_back(
        "Targets are not rescaled per output function: functions with range [0, 1] "
        "cannot reach the negative targets of (sin, cos) and x in [-1, 1], as with "
        "FANNTool's detection on the same data.");
    for (const auto& sk : act.skipped) {
      r.notes.push_back("Skipped " + std::string(nn::ActivationName(sk.activation)) + ": " +
                        sk.reason + ".");
    }
    if (ctx.quick) {
      r.notes.push_back(
          "Quick mode: reduced problems (72 headings; 16 points x 4 headings), "
          "200 epochs, 1 seed, activation subset " +
          Join(QuickActivations()) + ".");
    }
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!s.complete) {
    r.notes.push_back("Incomplete grid: " + std::to_string(s.cells_done) + " of " +
                      std::to_string(s.cells_total) + " cells (shard " + shard +
                      "); merge the shards with --merge DIR... -o OUT.");
  }
  json& m = r.metrics;
  m["cells_total"] = s.cells_total;
  m["cells_done"] = s.cells_done;
  m["cells_computed"] = s.cells_computed;
  m["cells_skipped_existing"] = s.cells_skipped_existing;
  m["complete"] = s.complete;
  m["shard"] = shard;
  m["threads"] = ctx.threads;
  m["compute_seconds"] = s.compute_seconds;
  m["wall_seconds"] = wall;
  m["cells_per_second"] = s.compute_seconds > 0 ? s.cells_computed / s.compute_seconds : 0.0;
  m["best"] = s.selection.value("best", json::object());
  for (auto& t : s.tables) r.tables.push_back({std::move(t), {}});
  for (auto& [files, caption] : s.figures) {
    r.figures.push_back(FigureRef::From(files, caption));
  }
  r.notes.push_back("Every cell: " + (ctx.out_dir / "cells").string() +
                    "/<id>.json; all cells: selection.json; tables: selection.md.");
  return r;
}

void RegisterSelection() {
  RegisterExperiment("selection",
                     "training method and activation function selection grids "
                     "(thesis Appendix A, Tables A.1-A.7)",
                     RunSelectionExperiment);
}

}  // namespace annloc
