#include "annloc/experiments/experiment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <locale>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/datasets.h"
#include "annloc/io/run_view.h"

namespace annloc {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::mutex g_mutex;

std::vector<ExperimentInfo>& Registry() {
  static std::vector<ExperimentInfo> registry;
  return registry;
}

bool ValidName(const std::string& name) {
  if (name.empty() || name == "list") return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

std::string FormatValue(double v) {
  if (!std::isfinite(v)) return io::FormatNumber(v);
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s.precision(4);
  s << v;
  return s.str();
}

std::string Seconds(double s) {
  std::ostringstream o;
  o.imbue(std::locale::classic());
  o.setf(std::ios::fixed);
  o.precision(2);
  o << s;
  return o.str();
}

std::string TargetText(const Target& t) {
  return ComparisonText(t.comparison) + " " + FormatValue(t.threshold);
}

void Flatten(const json& v, const std::string& pointer,
             std::vector<std::pair<std::string, std::string>>* out) {
  if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it) {
      Flatten(it.value(), pointer + "/" + it.key(), out);
    }
  } else if (v.is_array()) {
    // Long arrays (curves) belong in CSVs, not in tables.
    if (v.size() > 10) return;
    for (std::size_t i = 0; i < v.size(); ++i) {
      Flatten(v[i], pointer + "/" + std::to_string(i), out);
    }
  } else if (v.is_number()) {
    out->emplace_back(pointer, FormatValue(v.get<double>()));
  } else if (v.is_boolean()) {
    out->emplace_back(pointer, v.get<bool>() ? "true" : "false");
  } else if (v.is_null()) {
    out->emplace_back(pointer, "null");
  } else if (v.is_string()) {
    out->emplace_back(pointer, v.get<std::string>());
  }
}

fs::path Absolute(const fs::path& p, const fs::path& base) {
  if (p.empty()) return p;
  return (p.is_absolute() ? p : base / p).lexically_normal();
}

}  // namespace

std::string ComparisonText(Comparison c) {
  switch (c) {
    case Comparison::kLess:
      return "<";
    case Comparison::kLessEqual:
      return "<=";
    case Comparison::kGreater:
      return ">";
    case Comparison::kGreaterEqual:
      return ">=";
  }
  return "?";
}

TargetOutcome EvaluateTarget(const Target& target, const json& metrics) {
  TargetOutcome out;
  out.target = target;
  double x = 0.0;
  try {
    const json::json_pointer ptr(target.metric);
    if (!metrics.contains(ptr)) return out;
    const json& v = metrics.at(ptr);
    if (!v.is_number()) return out;
    x = v.get<double>();
  } catch (const json::exception&) {
    return out;  // malformed pointer or path through a non-container
  }
  if (std::isnan(x)) return out;
  out.value = x;
  switch (target.comparison) {
    case Comparison::kLess:
      out.met = x < target.threshold;
      break;
    case Comparison::kLessEqual:
      out.met = x <= target.threshold;
      break;
    case Comparison::kGreater:
      out.met = x > target.threshold;
      break;
    case Comparison::kGreaterEqual:
      out.met = x >= target.threshold;
      break;
  }
  return out;
}

void RegisterExperiment(const std::string& name, const std::string& description, ExperimentFn fn) {
  if (!ValidName(name)) {
    throw std::logic_error("RegisterExperiment: invalid name '" + name + "'");
  }
  if (!fn) throw std::logic_error("RegisterExperiment: no function for '" + name + "'");
  std::lock_guard<std::mutex> lock(g_mutex);
  for (const auto& e : Registry()) {
    if (e.name == name) {
      throw std::logic_error("RegisterExperiment: '" + name + "' registered twice");
    }
  }
  Registry().push_back({name, description, std::move(fn)});
}

bool UnregisterExperiment(const std::string& name) {
  std::lock_guard<std::mutex> lock(g_mutex);
  auto& r = Registry();
  const auto it =
      std::find_if(r.begin(), r.end(), [&](const ExperimentInfo& e) { return e.name == name; });
  if (it == r.end()) return false;
  r.erase(it);
  return true;
}

std::vector<ExperimentInfo> ListExperiments() {
  std::lock_guard<std::mutex> lock(g_mutex);
  return Registry();
}

std::optional<ExperimentInfo> FindExperiment(const std::string& name) {
  std::lock_guard<std::mutex> lock(g_mutex);
  for (const auto& e : Registry()) {
    if (e.name == name) return e;
  }
  return std::nullopt;
}

std::string ExperimentNames() {
  std::string out;
  for (const auto& e : ListExperiments()) {
    if (!out.empty()) out += ", ";
    out += e.name;
  }
  return out.empty() ? "(none registered)" : out;
}

std::vector<std::pair<std::string, std::string>> FlattenMetrics(const json& metrics) {
  std::vector<std::pair<std::string, std::string>> out;
  Flatten(metrics, "", &out);
  return out;
}

std::string RerunCommand(const ExperimentRun& run) {
  const ExperimentContext& c = run.context;
  std::string cmd = "annloc experiment " + run.name + " --seed " + std::to_string(c.seed);
  if (c.quick) cmd += " --quick";
  if (!c.world.empty()) cmd += " --world '" + c.world + "'";
  cmd += " --config '" + (c.out_dir / "config_used.yaml").string() + "'";
  cmd += " -o '" + c.out_dir.string() + "'";
  return cmd;
}

void AppendRunToReport(const ExperimentRun& run, io::Report& report, int* figure_number,
                       int* table_number) {
  report.Section(run.name);
  if (!run.description.empty()) report.Paragraph(run.description);
  if (!run.error.empty()) {
    report.Paragraph("FAILED: " + run.error);
  }
  for (const FigureRef& f : run.result.figures) {
    std::string caption = "Figure " + std::to_string((*figure_number)++) + ". " + f.caption;
    if (!f.rendered) {
      caption +=
          " (PNG not rendered: gnuplot unavailable or failed; the data (.csv) and "
          "script (.gp) are beside it.)";
    }
    report.Figure(f.path, caption);
  }
  for (const fs::path& v : io::FindRunViews(run.context.out_dir)) {
    report.Link(v, "Replay page " + v.filename().string() +
                       ": the run over time (map, trails, errors, confidence; scans and particles "
                       "where the run recorded them).");
  }
  for (const TableRef& t : run.result.tables) {
    io::ReportTable table = t.table;
    table.caption = "Table " + std::to_string((*table_number)++) + ". " + table.caption;
    if (!t.csv.empty()) table.caption += " (data: " + t.csv.filename().string() + ")";
    report.Table(table);
  }
  if (!run.outcomes.empty()) {
    io::ReportTable targets;
    targets.caption = "Targets of " + run.name;
    targets.header = {"metric", "value", "source"};
    for (const TargetOutcome& o : run.outcomes) {
      targets.rows.push_back(
          {o.target.metric, o.value ? FormatValue(*o.value) : "n/a", o.target.source});
      targets.targets.push_back(TargetText(o.target));
      targets.met.push_back(o.met);
    }
    report.Table(targets);
  }
  const auto metrics = FlattenMetrics(run.result.metrics);
  if (!metrics.empty()) {
    io::ReportTable m;
    m.caption = "Metrics of " + run.name + " (metrics.json)";
    m.header = {"metric", "value"};
    for (const auto& [k, v] : metrics) m.rows.push_back({k, v});
    report.Table(m);
  }
  if (!run.result.notes.empty()) report.List(run.result.notes);
  const ExperimentContext& c = run.context;
  report.KeyValues({{"seed", std::to_string(c.seed)},
                    {"quick", c.quick ? "yes" : "no"},
                    {"world", c.world.empty() ? "(default)" : c.world},
                    {"threads", std::to_string(c.threads)},
                    {"wall time (s)", Seconds(run.wall_time_s)},
                    {"output", c.out_dir.string()}});
  report.Paragraph("Re-run:");
  report.Code(RerunCommand(run));
  if (run.error.empty()) {
    YAML::Emitter e;
    e << (run.result.config_used.IsDefined() && !run.result.config_used.IsNull()
              ? run.result.config_used
              : c.config);
    report.Paragraph("Config used (config_used.yaml):");
    report.Code(e.c_str());
  }
}

fs::path ShippedConfigPath(const std::string& name) {
  return io::FindConfigsDirectory() / (name + ".yaml");
}

YAML::Node ShippedConfig(const std::string& name, bool quick) {
  const fs::path path = ShippedConfigPath(name);
  if (!fs::exists(path)) return YAML::Node();
  YAML::Node node = LoadConfigFile(path.string());
  if (!node.IsMap()) throw InputError(path.string() + ": not a map of config keys");
  YAML::Node out(YAML::NodeType::Map);
  for (const auto& kv : node) {
    if (kv.first.Scalar() != "quick") out[kv.first.Scalar()] = YAML::Clone(kv.second);
  }
  if (quick && node["quick"]) {
    if (!node["quick"].IsMap()) throw InputError(path.string() + ": 'quick' must be a map");
    out = MergeConfig(out, node["quick"]);
  }
  return out;
}

YAML::Node MergeConfig(const YAML::Node& base, const YAML::Node& user) {
  // Unmerged nodes are returned as they are, so their marks (the lines that
  // errors name) survive.
  if (!user || user.IsNull()) return base;
  if (!base || base.IsNull() || !base.IsMap() || !user.IsMap()) return user;
  YAML::Node out = YAML::Clone(base);
  for (const auto& kv : user) {
    const std::string key = kv.first.Scalar();
    out[key] = MergeConfig(out[key], kv.second);
  }
  return out;
}

YAML::Node CheckExperimentConfig(const std::string& name, const ExperimentContext& ctx) {
  const std::optional<ExperimentInfo> info = FindExperiment(name);
  if (!info) {
    throw InputError("unknown experiment '" + name + "' (valid: " + ExperimentNames() + ")");
  }
  ExperimentContext c = ctx;
  c.config = MergeConfig(ShippedConfig(name, ctx.quick), ctx.config);
  c.check_config_only = true;
  try {
    info->fn(c);
  } catch (const ConfigChecked& checked) {
    return checked.effective;
  }
  throw InputError("experiment " + name + ": ran past reading its config (no Finish())");
}

ExperimentRun RunExperiment(const std::string& name, const ExperimentContext& ctx) {
  const std::optional<ExperimentInfo> info = FindExperiment(name);
  if (!info) {
    throw InputError("unknown experiment '" + name + "' (valid: " + ExperimentNames() + ")");
  }
  if (ctx.out_dir.empty()) throw InputError("experiment " + name + ": no output directory");
  if (ctx.threads < 1) throw InputError("experiment " + name + ": threads must be >= 1");
  ExperimentRun run;
  run.name = name;
  run.description = info->description;
  run.context = ctx;
  run.context.config = MergeConfig(ShippedConfig(name, ctx.quick), ctx.config);
  run.context.out_dir = fs::absolute(ctx.out_dir).lexically_normal();
  const bool out_existed = fs::exists(run.context.out_dir);
  io::EnsureDirectory(run.context.out_dir);

  const auto start = std::chrono::steady_clock::now();
  try {
    run.result = info->fn(run.context);
  } catch (...) {
    // No partial output: a directory made here that the experiment left
    // empty (e.g. a config error) goes again.
    std::error_code ec;
    if (!out_existed && fs::is_empty(run.context.out_dir, ec) && !ec) {
      fs::remove(run.context.out_dir, ec);
    }
    throw;
  }
  run.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const fs::path& out = run.context.out_dir;
  for (FigureRef& f : run.result.figures) f.path = Absolute(f.path, out);
  for (TableRef& t : run.result.tables) t.csv = Absolute(t.csv, out);
  for (const Target& t : run.result.targets) {
    run.outcomes.push_back(EvaluateTarget(t, run.result.metrics));
  }

  // config_used.yaml
  {
    YAML::Node cfg = run.result.config_used;
    if (!cfg.IsDefined() || cfg.IsNull()) cfg = run.context.config;
    YAML::Emitter e;
    if (!cfg.IsDefined() || cfg.IsNull() || (cfg.IsMap() && cfg.size() == 0)) {
      e << YAML::BeginMap << YAML::EndMap;
    } else {
      e << cfg;
    }
    std::string text = "# Effective config of 'annloc experiment " + name +
                       "' (every setting, defaults included).\n# Re-run: " + RerunCommand(run) +
                       "\n";
    text += e.c_str();
    text += "\n";
    io::WriteFileAtomic(out / "config_used.yaml", text);
  }

  // metrics.json
  {
    json j;
    j["experiment"] = name;
    j["description"] = run.description;
    j["seed"] = run.context.seed;
    j["quick"] = run.context.quick;
    j["world"] = run.context.world;
    j["threads"] = run.context.threads;
    j["wall_time_s"] = run.wall_time_s;
    j["metrics"] = run.result.metrics;
    j["targets"] = json::array();
    for (const TargetOutcome& o : run.outcomes) {
      json t = {{"metric", o.target.metric},
                {"comparison", ComparisonText(o.target.comparison)},
                {"threshold", o.target.threshold},
                {"source", o.target.source},
                {"value", o.value ? json(*o.value) : json(nullptr)},
                {"met", o.met ? json(*o.met) : json(nullptr)}};
      j["targets"].push_back(t);
    }
    j["figures"] = json::array();
    for (const FigureRef& f : run.result.figures) {
      j["figures"].push_back({{"path", f.path.lexically_relative(out).generic_string()},
                              {"caption", f.caption},
                              {"rendered", f.rendered}});
    }
    j["notes"] = run.result.notes;
    const auto flagged = io::WriteJsonFile(out / "metrics.json", j);
    if (!flagged.empty()) {
      log::Warningf("%s: %zu non-finite metric(s) written as null", name.c_str(), flagged.size());
    }
  }

  // report.md fragment
  {
    io::Report report(name);
    int fig = 1, table = 1;
    AppendRunToReport(run, report, &fig, &table);
    report.Write(out, "report.md", "");
  }
  return run;
}

}  // namespace annloc
