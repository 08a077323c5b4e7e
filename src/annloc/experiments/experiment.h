#ifndef ANNLOC_EXPERIMENTS_EXPERIMENT_H_
#define ANNLOC_EXPERIMENTS_EXPERIMENT_H_

// The experiment registry. An experiment is a function from a context (where
// to write, seed, quick mode, world, user config) to a result (metrics,
// figures, tables, notes, targets). RunExperiment() runs one and writes its
// standard files into the output directory:
//
//   OUT/metrics.json      run info + result.metrics + every target's outcome
//   OUT/config_used.yaml  the effective config (defaults filled in); passing
//                         it back with --config reproduces the run
//   OUT/report.md         a report fragment: figures, tables, targets, notes
//   + whatever the experiment writes itself (CSVs, .gp + .png figures, nets).
//
// Writing an experiment (in src/annloc/experiments/<name>.cc):
//
//   ExperimentResult RunRotation(const ExperimentContext& ctx) {
//     ConfigReader cfg = ctx.Config();
//     const int epochs = cfg.Get("epochs", ctx.quick ? 20 : 200, 1, 100000);
//     cfg.Finish();                           // fail fast on unknown keys
//     ExperimentResult r;
//     r.config_used = cfg.Effective();
//     Rng rng(ctx.seed);
//     ... train, evaluate ...
//     r.metrics["heading_error_deg"] = ToJson(Summarize(errors));
//     r.figures.push_back(FigureRef::From(
//         io::WriteFigure(fig, ctx.out_dir / "error.png"), "Heading error ..."));
//     r.targets.push_back({"/heading_error_deg/median", Comparison::kLessEqual,
//                          5.0, "thesis Table 4.2"});
//     return r;
//   }
//   void RegisterRotation() {
//     RegisterExperiment("rotation", "heading from one laser scan (thesis 4.2)",
//                        RunRotation);
//   }
// and add RegisterRotation() to RegisterAllExperiments() (all_experiments.cc).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "annloc/experiments/config.h"
#include "annloc/io/plot.h"
#include "annloc/io/report.h"
#include "nlohmann/json.hpp"
#include "yaml-cpp/yaml.h"

namespace annloc {

struct ExperimentContext {
  std::filesystem::path out_dir;         // created by RunExperiment before the call
  uint64_t seed = 1;                     // seed every Rng from this (DeriveSeed for more)
  bool quick = false;                    // smaller sizes for a smoke run (minutes, not hours)
  std::string world;                     // world name or file; empty = experiment's default
  YAML::Node config;                     // the user's config for this experiment; may be null
  std::string config_source = "config";  // file name for error messages
  int threads = 1;                       // worker threads the experiment may use, >= 1
  // Stop once the config is read (ConfigReader::StopAfterFinish).
  bool check_config_only = false;

  // A reader over 'config' (see config.h).
  ConfigReader Config() const {
    ConfigReader r(config, config_source);
    if (check_config_only) r.StopAfterFinish();
    return r;
  }
  // out_dir / name.
  std::filesystem::path Path(const std::string& name) const { return out_dir / name; }
};

// A figure of the result. 'path' is the PNG; relative paths are relative to
// the experiment's out_dir.
struct FigureRef {
  std::filesystem::path path;
  std::string caption;   // one or two sentences: what is shown, with units
  bool rendered = true;  // false if gnuplot was missing/failed (data + .gp exist)

  static FigureRef From(const io::FigureFiles& files, std::string caption) {
    return {files.png, std::move(caption), files.rendered};
  }
};

// A table of the result, shown in the reports; 'csv' (optional, relative to
// out_dir) is where the same data was written for reuse.
struct TableRef {
  io::ReportTable table;
  std::filesystem::path csv;
};

enum class Comparison { kLess, kLessEqual, kGreater, kGreaterEqual };

// A number the experiment should reach (from the thesis or a named product goal).
struct Target {
  std::string metric;  // JSON pointer into ExperimentResult::metrics, "/a/b"
  Comparison comparison = Comparison::kLessEqual;
  double threshold = 0.0;
  std::string source;  // where it comes from, e.g. "thesis Table 5.3"
};

struct TargetOutcome {
  Target target;
  std::optional<double> value;  // nullopt: metric missing, not a number, or null
  std::optional<bool> met;      // nullopt when there is no value
};

// "<", "<=", ">", ">=".
std::string ComparisonText(Comparison c);
// Looks the metric up and compares it. Never throws for a missing metric.
TargetOutcome EvaluateTarget(const Target& target, const nlohmann::json& metrics);

struct ExperimentResult {
  nlohmann::json metrics = nlohmann::json::object();
  std::vector<FigureRef> figures;
  std::vector<TableRef> tables;
  std::vector<std::string> notes;  // caveats, deviations from the thesis
  std::vector<Target> targets;
  // The effective config (ConfigReader::Effective()); if left null,
  // config_used.yaml holds the user's config as given.
  YAML::Node config_used;
};

using ExperimentFn = std::function<ExperimentResult(const ExperimentContext&)>;

struct ExperimentInfo {
  std::string name;         // [a-z0-9_-]+, not "list"
  std::string description;  // one line
  ExperimentFn fn;
};

// Adds an experiment. Throws std::logic_error for a duplicate or invalid
// name (a programming error). Thread-safe.
void RegisterExperiment(const std::string& name, const std::string& description, ExperimentFn fn);
// Removes one (for tests); returns whether it existed.
bool UnregisterExperiment(const std::string& name);
// All experiments in registration order.
std::vector<ExperimentInfo> ListExperiments();
// nullopt if unknown.
std::optional<ExperimentInfo> FindExperiment(const std::string& name);
// "a, b, c" - for error messages.
std::string ExperimentNames();

// Registers every built-in experiment (idempotent). Defined in
// all_experiments.cc; an experiment is added by one line there.
void RegisterAllExperiments();

// One finished run.
struct ExperimentRun {
  std::string name;
  std::string description;
  ExperimentContext context;
  ExperimentResult result;
  std::vector<TargetOutcome> outcomes;
  double wall_time_s = 0.0;
  std::string error;  // non-empty if the experiment threw (set by Reproduce)
};

// The experiment's shipped config: <name>.yaml in io::FindConfigsDirectory()
// (configs/ of the source tree, or share/annloc/configs when installed), its keys with their
// values; a 'quick' map in it holds the values of --quick runs. Null when the experiment ships
// none. 'quick' selects the values. Throws InputError for a malformed file.
YAML::Node ShippedConfig(const std::string& name, bool quick);
// Where that file is: <name>.yaml in io::FindConfigsDirectory().
std::filesystem::path ShippedConfigPath(const std::string& name);
// 'user' over 'base': maps merge key by key (recursively), anything else
// in 'user' replaces. Neither argument is changed.
YAML::Node MergeConfig(const YAML::Node& base, const YAML::Node& user);
// Runs experiment 'name' with 'config' (the shipped config under the user's)
// only as far as reading it: throws InputError naming an unknown key.
// Returns the effective configuration (every key read, defaults included).
YAML::Node CheckExperimentConfig(const std::string& name, const ExperimentContext& ctx);

// Runs experiment 'name' with 'ctx': creates ctx.out_dir, calls it, makes
// figure/table paths absolute, evaluates the targets, and writes
// metrics.json, config_used.yaml and report.md into ctx.out_dir. Throws
// InputError for an unknown name (listing the valid ones); exceptions of the
// experiment propagate (and none of the three files is written). The
// experiment reads ShippedConfig(name, ctx.quick) with ctx.config over it.
ExperimentRun RunExperiment(const std::string& name, const ExperimentContext& ctx);

// The command line that re-runs 'run' from its config_used.yaml.
std::string RerunCommand(const ExperimentRun& run);

// Appends a run to a report: description, figures (captions prefixed
// "Figure N." using and advancing *figure_number), tables, metrics against
// targets, notes, run settings and config. Used for the per-experiment
// fragment and the reproduce report.
void AppendRunToReport(const ExperimentRun& run, io::Report& report, int* figure_number,
                       int* table_number);

// Flattens the numeric leaves of 'metrics' into (JSON pointer, value) rows.
std::vector<std::pair<std::string, std::string>> FlattenMetrics(const nlohmann::json& metrics);

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_EXPERIMENT_H_
