#include "annloc/experiments/reproduce.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <exception>
#include <locale>
#include <sstream>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/common/progress.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/report.h"

namespace annloc {

namespace fs = std::filesystem;

namespace {

std::string Seconds(double s) {
  std::ostringstream o;
  o.imbue(std::locale::classic());
  o.setf(std::ios::fixed);
  o.precision(s < 10 ? 2 : 1);
  o << s;
  return o.str();
}

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

std::string ShortValue(double v) {
  std::ostringstream o;
  o.imbue(std::locale::classic());
  o.precision(4);
  o << v;
  return o.str();
}

}  // namespace

ReproduceSummary Reproduce(const ReproduceOptions& options) {
  if (options.threads < 1) throw InputError("reproduce: threads must be >= 1");
  if (options.out_dir.empty()) throw InputError("reproduce: no output directory");
  // Which experiments, in which order.
  std::vector<ExperimentInfo> selected;
  if (options.only.empty()) {
    selected = ListExperiments();
  } else {
    for (const std::string& name : options.only) {
      const auto info = FindExperiment(name);
      if (!info) {
        throw InputError("reproduce: unknown experiment '" + name +
                         "' (valid: " + ExperimentNames() + ")");
      }
      if (std::none_of(selected.begin(), selected.end(),
                       [&](const ExperimentInfo& e) { return e.name == name; })) {
        selected.push_back(*info);
      }
    }
  }
  // The config: a map from experiment name to its section.
  // Sections of experiments that are not selected are allowed (one file for
  // all, used with --only); other keys are errors.
  ConfigReader config(options.config, options.config_source);
  for (const ExperimentInfo& e : ListExperiments()) config.Has(e.name);
  config.Finish();
  std::vector<YAML::Node> sections;
  for (const ExperimentInfo& e : selected) {
    sections.push_back(config.Has(e.name) ? YAML::Node(options.config[e.name]) : YAML::Node());
  }

  const fs::path out = fs::absolute(options.out_dir).lexically_normal();
  io::EnsureDirectory(out);
  ReproduceSummary summary;
  Progress progress("reproduce", static_cast<long>(selected.size()));
  const bool verbose = IsTerminal(stderr);
  for (std::size_t i = 0; i < selected.size(); ++i) {
    const ExperimentInfo& e = selected[i];
    progress.Update(static_cast<long>(i), e.name);
    ExperimentContext ctx;
    ctx.out_dir = out / e.name;
    ctx.seed = options.seed;
    ctx.quick = options.quick;
    ctx.world = options.world;
    ctx.config = sections[i];
    ctx.config_source = options.config_source;
    ctx.threads = options.threads;
    const auto start = std::chrono::steady_clock::now();
    ExperimentRun run;
    try {
      run = RunExperiment(e.name, ctx);
    } catch (const std::exception& ex) {
      run = ExperimentRun{};
      run.name = e.name;
      run.description = e.description;
      run.context = ctx;
      run.context.out_dir = ctx.out_dir;
      run.error = ex.what();
      run.wall_time_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ++summary.failed;
    }
    for (const TargetOutcome& o : run.outcomes) {
      ++summary.targets_total;
      if (o.met.value_or(false)) ++summary.targets_met;
    }
    if (verbose) {
      progress.Finish();
      if (run.error.empty()) {
        int met = 0;
        for (const auto& o : run.outcomes) met += o.met.value_or(false) ? 1 : 0;
        log::Infof("%s: %s s, %d/%zu targets met", e.name.c_str(), Seconds(run.wall_time_s).c_str(),
                   met, run.outcomes.size());
      } else {
        log::Infof("%s: FAILED: %s", e.name.c_str(), run.error.c_str());
      }
    }
    summary.runs.push_back(std::move(run));
  }
  progress.Update(static_cast<long>(selected.size()), "report");
  progress.Finish();

  // The report.
  io::Report report("annloc: reproduction of Swords (2012), ANN localization");
  report.Paragraph(
      std::string("Generated ") + UtcNow() + " by 'annloc reproduce" +
      (options.quick ? " --quick" : "") + " --seed " + std::to_string(options.seed) + "'. " +
      (options.quick ? "Quick mode: reduced sizes, numbers are indicative only. " : "") +
      "Every experiment has its own directory with metrics.json, "
      "config_used.yaml, CSVs and gnuplot scripts behind each figure.");
  report.Section("Summary");
  {
    io::ReportTable t;
    t.header = {"experiment", "status", "wall time (s)", "targets met", "description"};
    double total = 0;
    for (const ExperimentRun& r : summary.runs) {
      int met = 0;
      for (const auto& o : r.outcomes) met += o.met.value_or(false) ? 1 : 0;
      total += r.wall_time_s;
      t.rows.push_back({r.name, r.error.empty() ? "ok" : "FAILED", Seconds(r.wall_time_s),
                        std::to_string(met) + "/" + std::to_string(r.outcomes.size()),
                        r.description});
    }
    t.rows.push_back(
        {"total", summary.failed ? std::to_string(summary.failed) + " failed" : "ok",
         Seconds(total),
         std::to_string(summary.targets_met) + "/" + std::to_string(summary.targets_total), ""});
    report.Table(t);
  }
  report.Section("Targets");
  {
    io::ReportTable t;
    t.caption = "Every metric with a target, against it";
    t.header = {"experiment", "metric", "value", "source"};
    for (const ExperimentRun& r : summary.runs) {
      for (const TargetOutcome& o : r.outcomes) {
        t.rows.push_back(
            {r.name, o.target.metric, o.value ? ShortValue(*o.value) : "n/a", o.target.source});
        t.targets.push_back(ComparisonText(o.target.comparison) + " " +
                            ShortValue(o.target.threshold));
        t.met.push_back(o.met);
      }
    }
    if (t.rows.empty()) {
      report.Paragraph("No experiment declared a target.");
    } else {
      report.Table(t);
    }
  }
  report.Section("Seeds");
  {
    std::vector<std::pair<std::string, std::string>> kv = {
        {"master seed", std::to_string(options.seed)}};
    for (const ExperimentRun& r : summary.runs) {
      kv.emplace_back(r.name, std::to_string(r.context.seed));
    }
    report.KeyValues(kv);
  }
  int figure_number = 1, table_number = 1;
  for (const ExperimentRun& r : summary.runs) {
    AppendRunToReport(r, report, &figure_number, &table_number);
  }
  const fs::path report_dir = out / "report";
  report.Write(report_dir);
  summary.report_md = report_dir / "report.md";
  summary.report_html = report_dir / "index.html";
  return summary;
}

}  // namespace annloc
