// annloc experiment list
// annloc experiment NAME -o OUTDIR [--config FILE] [--set key=value]...
//                        [--world W] [--seed N] [--quick] [--threads N]
// annloc experiment selection -o OUTDIR [--problems a,b] [--data F.data]...
//                        [--methods m,...] [--activations f,...] [--epochs N]
//                        [--seeds K] [--shard I/N] [common options]
// annloc experiment selection --merge DIR [DIR...] -o OUT
// annloc experiment real -o OUTDIR [--dataset NAME|LOG[,...]] [--raw LOG --pairing FILE]
//                        [common options]
// annloc reproduce [-o out] [--quick] [--seed N] [--only a,b] [--config FILE]
//                  [--set name.key=value]... [--world W] [--threads N]
//
// One subcommand per registered experiment (so `annloc experiment rotation
// --help` works); adding an experiment needs only its Register call in
// RegisterAllExperiments(). Options beyond the common ones come from the
// experiment's YAML config and --set overrides.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/experiments/config.h"
#include "annloc/experiments/experiment.h"
#include "annloc/experiments/reproduce.h"
#include "annloc/experiments/selection_experiment.h"
#include "annloc/experiments/selection_run.h"
#include "annloc/io/output_guard.h"
#include "apps/annloc/commands.h"

namespace annloc::cli {

namespace {

struct CommonArgs {
  std::string out;
  std::string config;
  std::string world;
  uint64_t seed = 1;
  bool quick = false;
  int threads = 0;  // 0 = all hardware threads
  std::vector<std::string> sets;
};

void AddCommonOptions(CLI::App* sub, CommonArgs* a, bool out_required) {
  auto* o = sub->add_option("-o,--output", a->out, "Output directory");
  if (out_required) o->required();
  sub->add_option("--config", a->config,
                  "YAML config over the experiment's shipped one (config_used.yaml of an "
                  "earlier run reproduces it)");
  sub->add_option("--set", a->sets,
                  "Override a config key, parsed as YAML: --set epochs=50 (repeatable)")
      ->allow_extra_args(false);
  sub->add_option("--world", a->world, "World name or file (default: the experiment's)");
  sub->add_option("--seed", a->seed, "Random seed")->capture_default_str();
  sub->add_flag("--quick", a->quick, "Reduced sizes for a fast smoke run");
  sub->add_option("--threads", a->threads, "Worker threads (0 = all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
}

int Threads(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw > 0 ? static_cast<int>(hw) : 1;
}

// The user's config: the file (if any) with the --set overrides applied.
YAML::Node BuildConfig(const CommonArgs& a, std::string* source) {
  io::CheckOutputDirectories({{"-o", a.out}}, {{"--config", a.config}});
  YAML::Node config = LoadConfigFile(a.config);
  *source = a.config.empty() ? "--set" : a.config;
  for (const std::string& s : a.sets) ApplyOverride(config, s);
  return config;
}

std::string Join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : " ") + s;
  return out;
}

void PrintTargets(const ExperimentRun& run) {
  for (const TargetOutcome& o : run.outcomes) {
    std::printf("  %-4s %s = %s (target %s %g; %s)\n", o.met ? (*o.met ? "ok" : "MISS") : "n/a",
                o.target.metric.c_str(), o.value ? std::to_string(*o.value).c_str() : "n/a",
                ComparisonText(o.target.comparison).c_str(), o.target.threshold,
                o.target.source.c_str());
  }
}

// Adds an experiment's dedicated options to the config (before running).
using ConfigHook = std::function<void(YAML::Node&)>;

ExperimentRun RunOne(const std::string& name, const CommonArgs& a, const ConfigHook& hook = {}) {
  ExperimentContext ctx;
  ctx.out_dir = a.out;
  ctx.seed = a.seed;
  ctx.quick = a.quick;
  ctx.world = a.world;
  ctx.config = BuildConfig(a, &ctx.config_source);
  if (hook) hook(ctx.config);
  ctx.threads = Threads(a.threads);
  const ExperimentRun run = RunExperiment(name, ctx);
  int met = 0;
  for (const auto& o : run.outcomes) met += o.met.value_or(false) ? 1 : 0;
  std::printf(
      "%s: done in %.1f s; %d/%zu targets met; wrote %s/{metrics.json,"
      "config_used.yaml,report.md}\n",
      name.c_str(), run.wall_time_s, met, run.outcomes.size(),
      run.context.out_dir.string().c_str());
  PrintTargets(run);
  return run;
}

// ---------------------------------------------------------------------------
// `annloc experiment selection`: dedicated flags for the keys of the
// selection experiment's config (selection_experiment.h). Each flag sets its
// key after --config and --set are applied; giving a flag and --set for the
// same key is an error.

struct SelectionArgs {
  std::vector<std::string> problems;     // key 'problems'
  std::vector<std::string> data;         // key 'data'
  std::vector<std::string> methods;      // key 'methods'
  std::vector<std::string> activations;  // key 'activations'
  int epochs = 2000;                     // key 'epochs', [1, 1000000]
  int seeds = 3;                         // key 'seeds', [1, 1000]
  std::string shard;                     // key 'shard', "I/N"
  std::vector<std::string> merge;        // key 'merge'
};

// (flag, config key) of the grid options, in the order of --help.
const std::vector<std::pair<std::string, std::string>>& SelectionFlags() {
  static const std::vector<std::pair<std::string, std::string>> kFlags = {
      {"--problems", "problems"}, {"--data", "data"},
      {"--methods", "methods"},   {"--activations", "activations"},
      {"--epochs", "epochs"},     {"--seeds", "seeds"},
      {"--shard", "shard"}};
  return kFlags;
}

void AddSelectionOptions(CLI::App* sub, SelectionArgs* s) {
  std::string names;
  for (const auto& p : SelectionProblemNames()) names += (names.empty() ? "" : ",") + p;
  sub->add_option("--problems", s->problems,
                  "Built-in problems, comma-separated (default: all: " + names +
                      "; none when --data is given)")
      ->delimiter(',');
  sub->add_option("--data", s->data,
                  "FANN .data file as a further problem named after its file stem "
                  "(every 4th row is the test set); repeatable or comma-separated")
      ->delimiter(',')
      ->check(CLI::ExistingFile);
  sub->add_option("--methods", s->methods,
                  "Training methods of grid 1, comma-separated, or 'all' (default: all)")
      ->delimiter(',');
  sub->add_option("--activations", s->activations,
                  "Activation functions of grid 2 (FANN names or indices), "
                  "comma-separated, or 'all' (default: all trainable but SOFTMAX)")
      ->delimiter(',');
  sub->add_option("--epochs", s->epochs, "Training epochs per seed (default 2000; --quick 200)")
      ->check(CLI::Range(1, 1000000));
  sub->add_option("--seeds", s->seeds, "Seeds per cell, medians reported (default 3; --quick 1)")
      ->check(CLI::Range(1, 1000));
  sub->add_option("--shard", s->shard,
                  "Run only every N-th cell: cells with index % N == I-1 (e.g. 2/8)");
  sub->add_option("--merge", s->merge,
                  "Join the cells of these shard output directories into -o OUT "
                  "(no training; takes no grid options)")
      ->delimiter(',');
}

// The key of a "--set key=value" assignment.
std::string SetKey(const std::string& assignment) {
  std::string k = assignment.substr(0, assignment.find('='));
  const auto b = k.find_first_not_of(" \t"), e = k.find_last_not_of(" \t");
  return b == std::string::npos ? "" : k.substr(b, e - b + 1);
}

// "--methods: " + the library's message (which lists the valid names).
template <typename F>
void WithFlag(const std::string& flag, F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    throw InputError(flag + ": " + e.what());
  }
}

YAML::Node Sequence(const std::vector<std::string>& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (const auto& x : v) n.push_back(x);
  return n;
}

// Checks the flags (so that a bad name fails before any output is written)
// and sets their keys in 'config'.
void ApplySelectionArgs(const CLI::App& sub, const SelectionArgs& s, const CommonArgs& a,
                        YAML::Node& config) {
  auto given = [&sub](const std::string& flag) { return sub.count(flag) > 0; };
  std::vector<std::pair<std::string, std::string>> flags = SelectionFlags();
  flags.emplace_back("--merge", "merge");
  for (const auto& [flag, key] : flags) {
    if (!given(flag)) continue;
    for (const std::string& set : a.sets) {
      if (SetKey(set) == key) {
        throw InputError(flag + " and --set " + key + "=... both given; use one of them");
      }
    }
  }
  if (!config || config.IsNull()) config = YAML::Node(YAML::NodeType::Map);
  if (given("--merge")) {
    for (const auto& [flag, key] : SelectionFlags()) {
      if (given(flag)) {
        throw InputError("--merge joins finished shards and takes no grid options (got " + flag +
                         ")");
      }
    }
    for (const std::string& d : s.merge) {
      if (!std::filesystem::is_regular_file(std::filesystem::path(d) / "plan.json")) {
        throw InputError("--merge: '" + d +
                         "' has no plan.json (not an 'annloc experiment selection' output)");
      }
    }
    config["merge"] = Sequence(s.merge);
    return;
  }
  if (given("--problems")) {
    const std::vector<std::string> valid = SelectionProblemNames();
    std::string list;
    for (const auto& v : valid) list += (list.empty() ? "" : ", ") + v;
    for (const std::string& p : s.problems) {
      if (std::find(valid.begin(), valid.end(), p) == valid.end()) {
        throw InputError("--problems: unknown problem '" + p + "' (valid: " + list +
                         "; other data with --data FILE.data)");
      }
    }
    config["problems"] = Sequence(s.problems);
  }
  if (given("--data")) config["data"] = Sequence(s.data);
  if (given("--methods")) {
    WithFlag("--methods", [&] { ParseSelectionMethods(s.methods); });
    config["methods"] = Sequence(s.methods);
  }
  if (given("--activations")) {
    WithFlag("--activations", [&] { ParseSelectionActivations(s.activations); });
    config["activations"] = Sequence(s.activations);
  }
  if (given("--epochs")) config["epochs"] = s.epochs;
  if (given("--seeds")) config["seeds"] = s.seeds;
  if (given("--shard")) {
    int i = 0, n = 0;
    WithFlag("--shard", [&] { ParseShard(s.shard, &i, &n); });
    config["shard"] = s.shard;
  }
}

// ---------------------------------------------------------------------------
// `annloc experiment real`: --dataset, --raw and --pairing set the keys
// 'dataset', 'raw_log' and 'pairing' (after --config and --set; a flag and
// --set for the same key is an error).

struct RealArgs {
  std::vector<std::string> datasets;  // key 'dataset', comma-joined
  std::string raw;                    // key 'raw_log'
  std::string pairing;                // key 'pairing'
};

void AddRealOptions(CLI::App* sub, RealArgs* r) {
  sub->add_option("--dataset", r->datasets,
                  "Buildings: shipped names (all, intel-lab, aces, mit-csail) or corrected "
                  "CARMEN logs (each named by its file's stem); comma-separated")
      ->delimiter(',');
  sub->add_option("--raw", r->raw,
                  "Raw CARMEN log with the robot's own odometry for the single --dataset log "
                  "(needs --pairing)")
      ->check(CLI::ExistingFile);
  sub->add_option("--pairing", r->pairing,
                  "Pairing of the raw log's scans with the corrected log's (10 numbers a row, "
                  "as MIT CSAIL's csail-corrected-to-raw.txt)")
      ->check(CLI::ExistingFile);
}

void ApplyRealArgs(const CLI::App& sub, const RealArgs& r, const CommonArgs& a,
                   YAML::Node& config) {
  const std::vector<std::pair<std::string, std::string>> flags = {
      {"--dataset", "dataset"}, {"--raw", "raw_log"}, {"--pairing", "pairing"}};
  for (const auto& [flag, key] : flags) {
    if (sub.count(flag) == 0) continue;
    for (const std::string& set : a.sets) {
      if (SetKey(set) == key) {
        throw InputError(flag + " and --set " + key + "=... both given; use one of them");
      }
    }
  }
  if (!config || config.IsNull()) config = YAML::Node(YAML::NodeType::Map);
  if (sub.count("--dataset") > 0) {
    std::string joined;
    for (const std::string& d : r.datasets) joined += (joined.empty() ? "" : ",") + d;
    config["dataset"] = joined;
  }
  if (sub.count("--raw") > 0) config["raw_log"] = r.raw;
  if (sub.count("--pairing") > 0) config["pairing"] = r.pairing;
}

void PrintSelectionSummary(const ExperimentRun& run) {
  const nlohmann::json& m = run.result.metrics;
  if (!m.contains("cells_total")) return;
  std::printf(
      "selection: %lld of %lld cells done (%lld trained in %.1f s = %.3g cells/s, %lld found "
      "done); %s; %s/selection.json\n",
      m.value("cells_done", 0LL), m.value("cells_total", 0LL), m.value("cells_computed", 0LL),
      m.value("compute_seconds", 0.0), m.value("cells_per_second", 0.0),
      m.value("cells_skipped_existing", 0LL),
      m.value("complete", false) ? "complete" : "incomplete (merge the shards)",
      run.context.out_dir.string().c_str());
}

}  // namespace

void RegisterExperimentCommands(CLI::App& app) {
  RegisterAllExperiments();

  // --- experiment ---
  CLI::App* exp = app.add_subcommand(
      "experiment", "Run one experiment: writes metrics.json, CSVs, figures, config_used.yaml");
  exp->allow_extras();  // unknown names are reported below, with the valid ones
  CLI::App* list = exp->add_subcommand("list", "List the experiments");
  list->allow_extras(false);
  std::vector<std::pair<CLI::App*, std::shared_ptr<CommonArgs>>> subs;
  auto sel = std::make_shared<SelectionArgs>();
  auto real = std::make_shared<RealArgs>();
  for (const ExperimentInfo& e : ListExperiments()) {
    CLI::App* sub = exp->add_subcommand(e.name, e.description);
    sub->allow_extras(false);  // (inherited from 'experiment' otherwise)
    auto args = std::make_shared<CommonArgs>();
    AddCommonOptions(sub, args.get(), /*out_required=*/true);
    sub->footer("Config: " + ShippedConfigPath(e.name).string() +
                " lists every key with the value used; --config and --set go over it.");
    if (e.name == "selection") AddSelectionOptions(sub, sel.get());
    if (e.name == "real") AddRealOptions(sub, real.get());
    subs.emplace_back(sub, args);
  }
  exp->callback([exp, list, subs, sel, real] {
    const std::vector<std::string> extra = exp->remaining();
    if (list->parsed()) {
      if (!extra.empty()) throw InputError("experiment list: unexpected '" + Join(extra) + "'");
      const auto all = ListExperiments();
      if (all.empty()) std::printf("(no experiments registered)\n");
      for (const ExperimentInfo& e : all) {
        std::printf("%-14s %s\n", e.name.c_str(), e.description.c_str());
      }
      return;
    }
    for (const auto& [sub, args] : subs) {
      if (!sub->parsed()) continue;
      if (!extra.empty()) {
        throw InputError("experiment " + sub->get_name() + ": unexpected argument(s) '" +
                         Join(extra) + "' (see --help)");
      }
      if (sub->get_name() == "selection") {
        const CommonArgs& a = *args;
        const ExperimentRun run = RunOne("selection", a, [sub, sel, &a](YAML::Node& config) {
          ApplySelectionArgs(*sub, *sel, a, config);
        });
        PrintSelectionSummary(run);
        return;
      }
      if (sub->get_name() == "real") {
        const CommonArgs& a = *args;
        RunOne("real", a,
               [sub, real, &a](YAML::Node& config) { ApplyRealArgs(*sub, *real, a, config); });
        return;
      }
      RunOne(sub->get_name(), *args);
      return;
    }
    if (!extra.empty()) {
      throw InputError("unknown experiment '" + extra.front() + "' (valid: list, " +
                       ExperimentNames() + ")");
    }
    throw InputError("experiment: name missing (valid: list, " + ExperimentNames() + ")");
  });

  // --- reproduce ---
  CLI::App* rep = app.add_subcommand(
      "reproduce", "Run all experiments and write out/report/{index.html,report.md}");
  auto rargs = std::make_shared<CommonArgs>();
  rargs->out = "out";
  AddCommonOptions(rep, rargs.get(), /*out_required=*/false);
  rep->get_option("--output")->capture_default_str();
  rep->get_option("--set")->description(
      "Override a config key of one experiment: --set rotation.epochs=50 (repeatable)");
  rep->get_option("--config")
      ->description("YAML file with one section per experiment ({rotation: {epochs: 50}, ...})");
  auto only = std::make_shared<std::vector<std::string>>();
  rep->add_option("--only", *only, "Comma-separated experiments to run (default: all)")
      ->delimiter(',');
  rep->callback([rargs, only] {
    ReproduceOptions o;
    o.out_dir = rargs->out;
    o.quick = rargs->quick;
    o.seed = rargs->seed;
    o.only = *only;
    o.threads = Threads(rargs->threads);
    o.world = rargs->world;
    o.config = BuildConfig(*rargs, &o.config_source);
    if (ListExperiments().empty()) {
      log::Warningf("no experiments are registered");
    }
    const ReproduceSummary s = Reproduce(o);
    std::printf(
        "reproduce: %zu experiment(s), %d/%d targets met, %d failed\n"
        "report: %s\n        %s\n",
        s.runs.size(), s.targets_met, s.targets_total, s.failed, s.report_html.string().c_str(),
        s.report_md.string().c_str());
    if (s.failed > 0) {
      std::string names;
      for (const auto& r : s.runs) {
        if (!r.error.empty()) names += (names.empty() ? "" : ", ") + r.name;
      }
      throw CLI::RuntimeError(std::to_string(s.failed) + " experiment(s) failed: " + names +
                                  " (see " + s.report_md.string() + ")",
                              1);
    }
  });
}

}  // namespace annloc::cli
