// annloc experiment list
// annloc experiment NAME -o OUTDIR [--config FILE] [--set key=value]...
//                        [--world W] [--seed N] [--quick] [--threads N]
// annloc reproduce [-o out] [--quick] [--seed N] [--only a,b] [--config FILE]
//                  [--set name.key=value]... [--world W] [--threads N]
//
// One subcommand per registered experiment (so `annloc experiment rotation
// --help` works); adding an experiment needs only its Register call in
// RegisterAllExperiments(). Options beyond the common ones come from the
// experiment's YAML config and --set overrides.

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/experiments/config.h"
#include "annloc/experiments/experiment.h"
#include "annloc/experiments/reproduce.h"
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
                  "YAML config file (config_used.yaml of an earlier run reproduces it)");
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
    std::printf("  %-4s %s = %s (target %s %g; %s)\n",
                o.met ? (*o.met ? "ok" : "MISS") : "n/a", o.target.metric.c_str(),
                o.value ? std::to_string(*o.value).c_str() : "n/a",
                ComparisonText(o.target.comparison).c_str(), o.target.threshold,
                o.target.source.c_str());
  }
}

void RunOne(const std::string& name, const CommonArgs& a) {
  ExperimentContext ctx;
  ctx.out_dir = a.out;
  ctx.seed = a.seed;
  ctx.quick = a.quick;
  ctx.world = a.world;
  ctx.config = BuildConfig(a, &ctx.config_source);
  ctx.threads = Threads(a.threads);
  const ExperimentRun run = RunExperiment(name, ctx);
  int met = 0;
  for (const auto& o : run.outcomes) met += o.met.value_or(false) ? 1 : 0;
  std::printf("%s: done in %.1f s; %d/%zu targets met; wrote %s/{metrics.json,"
              "config_used.yaml,report.md}\n",
              name.c_str(), run.wall_time_s, met, run.outcomes.size(),
              run.context.out_dir.string().c_str());
  PrintTargets(run);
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
  for (const ExperimentInfo& e : ListExperiments()) {
    CLI::App* sub = exp->add_subcommand(e.name, e.description);
    sub->allow_extras(false);  // (inherited from 'experiment' otherwise)
    auto args = std::make_shared<CommonArgs>();
    AddCommonOptions(sub, args.get(), /*out_required=*/true);
    subs.emplace_back(sub, args);
  }
  exp->callback([exp, list, subs] {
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
  rep->get_option("--config")->description(
      "YAML file with one section per experiment ({rotation: {epochs: 50}, ...})");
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
      std::fprintf(stderr, "annloc: warning: no experiments are registered\n");
    }
    const ReproduceSummary s = Reproduce(o);
    std::printf("reproduce: %zu experiment(s), %d/%d targets met, %d failed\n"
                "report: %s\n        %s\n",
                s.runs.size(), s.targets_met, s.targets_total, s.failed,
                s.report_html.string().c_str(), s.report_md.string().c_str());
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
