#include "annloc/experiments/selection.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>
#include <utility>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
#include "annloc/common/progress.h"
#include "annloc/common/random.h"
#include "annloc/io/atomic_file.h"
#include "annloc/nn/network.h"

namespace annloc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kPlanFormat = "annloc-selection-plan 1";
constexpr const char* kCellFormat = "annloc-selection-cell 1";
constexpr const char* kSelectionFormat = "annloc-selection 1";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A number, or null when it is not finite (so the files need no
// "non_finite" bookkeeping and read back identically).
json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double NumOf(const json& j, const char* key) {
  const auto it = j.find(key);
  return (it != j.end() && it->is_number()) ? it->get<double>() : kNaN;
}

double MedianOf(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool ValidProblemName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name) {
    if (!(std::islower(static_cast<unsigned char>(c)) ||
          std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '_')) {
      return false;
    }
  }
  return true;
}

std::string MethodNameList() {
  std::string s;
  for (nn::Algorithm a : nn::AllAlgorithms()) {
    if (!s.empty()) s += ", ";
    s += nn::AlgorithmName(a);
  }
  return s;
}

std::string DataFingerprint(const nn::TrainData& train, const nn::TrainData& test) {
  std::string bytes;
  auto add = [&bytes](const nn::TrainData& d) {
    const int64_t head[3] = {d.num_inputs, d.num_outputs, static_cast<int64_t>(d.size())};
    bytes.append(reinterpret_cast<const char*>(head), sizeof head);
    bytes.append(reinterpret_cast<const char*>(d.inputs.data()), d.inputs.size() * sizeof(float));
    bytes.append(reinterpret_cast<const char*>(d.outputs.data()), d.outputs.size() * sizeof(float));
  };
  add(train);
  add(test);
  return SelectionHash(bytes);
}

// The settings every cell depends on.
json CellSettingsJson(const SelectionOptions& o) {
  return json{{"epochs", o.epochs},       {"seeds", o.seeds},
              {"seed", o.seed},           {"hidden_neurons", o.hidden_neurons},
              {"steepness", o.steepness}, {"divergence_factor", o.divergence_factor}};
}

std::string CellFingerprint(const SelectionOptions& o, const SelectionCellSpec& c,
                            const std::string& data_fingerprint) {
  json j = CellSettingsJson(o);
  j["format"] = kCellFormat;
  j["grid"] = SelectionGridName(c.grid);
  j["algorithm"] = std::string(nn::AlgorithmName(c.algorithm));
  j["hidden"] = static_cast<int>(c.hidden);
  j["output"] = static_cast<int>(c.output);
  j["data"] = data_fingerprint;
  return SelectionHash(j.dump());
}

json CellKeyJson(const SelectionPlan& plan, const SelectionCellSpec& c) {
  json j{{"id", c.id},
         {"index", c.index},
         {"grid", SelectionGridName(c.grid)},
         {"problem", plan.problems[c.problem].name},
         {"method", std::string(nn::AlgorithmName(c.algorithm))},
         {"hidden", std::string(nn::ActivationName(c.hidden))},
         {"output", std::string(nn::ActivationName(c.output))},
         {"fingerprint", c.fingerprint}};
  return j;
}

fs::path CellPath(const fs::path& out_dir, const SelectionCellSpec& c) {
  return out_dir / "cells" / (c.id + ".json");
}

// The cell's result file if it exists and belongs to this cell and settings.
std::optional<json> ReadValidCell(const fs::path& path, const SelectionCellSpec& c) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  try {
    json j = io::ReadJsonFile(path);
    if (j.is_object() && j.value("format", "") == kCellFormat && j.value("id", "") == c.id &&
        j.value("fingerprint", "") == c.fingerprint && j.contains("status")) {
      return j;
    }
  } catch (const InputError&) {
  }
  return std::nullopt;
}

bool IsThreshold(nn::Activation a) {
  return a == nn::Activation::kThreshold || a == nn::Activation::kThresholdSymmetric;
}

std::string SkipReason(nn::Activation a) {
  if (IsThreshold(a)) return "not trainable: a step function has no derivative";
  if (a == nn::Activation::kGaussianStepwise) {
    return "not trainable: not implemented by FANN 2.2 (outputs 0)";
  }
  return "";
}

json OptionsToJson(const SelectionOptions& o) {
  json j = CellSettingsJson(o);
  j["seed"] = std::to_string(o.seed);  // exact for any 64-bit value
  json methods = json::array(), hidden = json::array(), output = json::array();
  for (auto a : o.methods) methods.push_back(std::string(nn::AlgorithmName(a)));
  for (auto a : o.hidden_activations) hidden.push_back(std::string(nn::ActivationName(a)));
  for (auto a : o.output_activations) output.push_back(std::string(nn::ActivationName(a)));
  j["methods"] = methods;
  j["hidden_activations"] = hidden;
  j["output_activations"] = output;
  j["method_hidden"] = std::string(nn::ActivationName(o.method_hidden));
  j["method_output"] = std::string(nn::ActivationName(o.method_output));
  j["activation_algorithm"] = std::string(nn::AlgorithmName(o.activation_algorithm));
  return j;
}

nn::Activation ActivationOrThrow(const std::string& name, const std::string& origin) {
  const auto a = nn::ActivationFromName(name);
  Require(a.has_value(), origin + ": unknown activation function '" + name + "'");
  return *a;
}
nn::Algorithm AlgorithmOrThrow(const std::string& name, const std::string& origin) {
  const auto a = nn::AlgorithmFromName(name);
  Require(a.has_value(), origin + ": unknown training method '" + name + "'");
  return *a;
}

SelectionOptions OptionsFromJson(const json& j, const std::string& origin) {
  SelectionOptions o;
  o.epochs = j.at("epochs").get<int>();
  o.seeds = j.at("seeds").get<int>();
  o.seed = std::stoull(j.at("seed").get<std::string>());
  o.hidden_neurons = j.at("hidden_neurons").get<int>();
  o.steepness = j.at("steepness").get<float>();
  o.divergence_factor = j.at("divergence_factor").get<double>();
  for (const auto& m : j.at("methods")) {
    o.methods.push_back(AlgorithmOrThrow(m.get<std::string>(), origin));
  }
  for (const auto& a : j.at("hidden_activations")) {
    o.hidden_activations.push_back(ActivationOrThrow(a.get<std::string>(), origin));
  }
  for (const auto& a : j.at("output_activations")) {
    o.output_activations.push_back(ActivationOrThrow(a.get<std::string>(), origin));
  }
  o.method_hidden = ActivationOrThrow(j.at("method_hidden").get<std::string>(), origin);
  o.method_output = ActivationOrThrow(j.at("method_output").get<std::string>(), origin);
  o.activation_algorithm =
      AlgorithmOrThrow(j.at("activation_algorithm").get<std::string>(), origin);
  return o;
}

// ---------------------------------------------------------------------------
// Rendering helpers.

std::string FormatMse(double v) {
  if (!std::isfinite(v)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// Marks: "*" best cell, "†" some seed diverged, "NaN" no finite result,
// "-" cell missing (not computed yet).
std::string CellText(const json& cell, const char* key, bool best) {
  const std::string status = cell.value("status", "missing");
  if (status == "missing") return "-";
  const double v = NumOf(cell, key);
  std::string s = FormatMse(v);
  if (status == "diverged") s += " †";
  if (status == "nan" && std::isfinite(v)) s += " (NaN)";
  if (best) s += " *";
  return s;
}

std::string StatusText(const json& cell) {
  const std::string status = cell.value("status", "missing");
  if (status == "ok" || status == "missing") return status;
  return status + " (" + std::to_string(cell.value("seeds_nan", 0)) + " NaN, " +
         std::to_string(cell.value("seeds_diverged", 0)) + " diverged of " +
         std::to_string(cell.value("seeds", 0)) + ")";
}

// Index of the cell with the lowest 'key' among cells with status "ok".
int BestIndex(const std::vector<const json*>& cells, const char* key) {
  int best = -1;
  double best_v = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < cells.size(); ++i) {
    if (!cells[i] || cells[i]->value("status", "") != "ok") continue;
    const double v = NumOf(*cells[i], key);
    if (std::isfinite(v) && v < best_v) {
      best_v = v;
      best = static_cast<int>(i);
    }
  }
  return best;
}

bool AllPositive(const std::vector<std::vector<double>>& values) {
  for (const auto& r : values) {
    for (double v : r) {
      if (std::isfinite(v) && v <= 0) return false;
    }
  }
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------

std::string SelectionGridName(SelectionGrid g) {
  return g == SelectionGrid::kMethod ? "method" : "activation";
}

std::string SelectionHash(const std::string& bytes) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::vector<nn::Algorithm> ParseSelectionMethods(const std::vector<std::string>& names) {
  std::vector<nn::Algorithm> out;
  auto add = [&out](nn::Algorithm a) {
    if (std::find(out.begin(), out.end(), a) == out.end()) out.push_back(a);
  };
  if (names.empty()) {
    for (nn::Algorithm a : nn::AllAlgorithms()) add(a);
    return out;
  }
  for (const std::string& n : names) {
    if (Lower(n) == "all") {
      for (nn::Algorithm a : nn::AllAlgorithms()) add(a);
      continue;
    }
    const auto a = nn::AlgorithmFromName(Lower(n));
    Require(a.has_value(),
            "unknown training method '" + n + "' (valid: " + MethodNameList() + ", all)");
    add(*a);
  }
  return out;
}

ActivationChoice ParseSelectionActivations(const std::vector<std::string>& names) {
  std::vector<nn::Activation> wanted;
  bool softmax_named = false;
  auto add = [&wanted](nn::Activation a) {
    if (std::find(wanted.begin(), wanted.end(), a) == wanted.end()) wanted.push_back(a);
  };
  auto add_all = [&] {
    for (nn::Activation a : nn::AllActivations()) {
      if (a != nn::Activation::kSoftmax) add(a);
    }
  };
  if (names.empty()) add_all();
  for (const std::string& n : names) {
    if (Lower(n) == "all") {
      add_all();
      continue;
    }
    std::optional<nn::Activation> a;
    if (!n.empty() && std::all_of(n.begin(), n.end(), [](char c) {
          return std::isdigit(static_cast<unsigned char>(c));
        })) {
      const int id = n.size() <= 3 ? std::stoi(n) : -1;
      if (nn::IsValidActivation(id)) a = static_cast<nn::Activation>(id);
    } else {
      a = nn::ActivationFromName(n);
    }
    Require(a.has_value(), "unknown activation function '" + n +
                               "' (valid: " + nn::ActivationNameList() + ", their FANN indices 0-" +
                               std::to_string(nn::kNumActivations - 1) + ", all)");
    if (*a == nn::Activation::kSoftmax) softmax_named = true;
    add(*a);
  }
  ActivationChoice choice;
  for (nn::Activation a : nn::AllActivations()) {
    const bool in = std::find(wanted.begin(), wanted.end(), a) != wanted.end();
    if (a == nn::Activation::kSoftmax) {
      choice.skipped.push_back({a, softmax_named
                                       ? "hidden layer: SOFTMAX is an output-layer function only"
                                       : "annloc's output-only function for class-probability "
                                         "targets; name it to include it as an output function"});
      continue;
    }
    if (in && !nn::IsTrainable(a)) choice.skipped.push_back({a, SkipReason(a)});
  }
  for (nn::Activation a : wanted) {
    if (!nn::IsTrainable(a)) continue;
    if (a != nn::Activation::kSoftmax) choice.hidden.push_back(a);
    choice.output.push_back(a);
  }
  return choice;
}

void SelectionOptions::Validate() const {
  Require(epochs >= 1 && epochs <= 1000000, "selection: epochs must be in [1, 1000000]");
  Require(seeds >= 1 && seeds <= 1000, "selection: seeds must be in [1, 1000]");
  Require(hidden_neurons >= 1 && hidden_neurons <= 10000,
          "selection: hidden_neurons must be in [1, 10000]");
  Require(steepness > 0 && steepness <= 1000, "selection: steepness must be in (0, 1000]");
  Require(divergence_factor > 1 && divergence_factor <= 1e9,
          "selection: divergence_factor must be in (1, 1e9]");
  for (nn::Activation a : hidden_activations) {
    Require(nn::IsTrainable(a) && a != nn::Activation::kSoftmax,
            "selection: hidden activation " + std::string(nn::ActivationName(a)) +
                " cannot be trained in a hidden layer");
  }
  for (nn::Activation a : output_activations) {
    Require(nn::IsTrainable(a), "selection: output activation " +
                                    std::string(nn::ActivationName(a)) + " is not trainable");
  }
  Require(nn::IsTrainable(method_hidden) && method_hidden != nn::Activation::kSoftmax,
          "selection: method_hidden must be a trainable hidden function");
  Require(nn::IsTrainable(method_output), "selection: method_output must be trainable");
}

SelectionPlan MakeSelectionPlan(const std::vector<SelectionProblem>& problems,
                                const SelectionOptions& options,
                                const std::vector<SkippedActivation>& skipped) {
  options.Validate();
  Require(!problems.empty(), "selection: no problems given");
  SelectionPlan plan;
  plan.options = options;
  plan.skipped = skipped;
  std::set<std::string> names;
  for (const SelectionProblem& p : problems) {
    Require(ValidProblemName(p.name),
            "selection: problem name '" + p.name + "' must be 1-64 characters of [a-z0-9_-]");
    Require(names.insert(p.name).second, "selection: duplicate problem '" + p.name + "'");
    Require(p.train.size() > 0 && p.test.size() > 0,
            "selection: problem '" + p.name + "' needs non-empty training and test sets");
    Require(p.train.num_inputs == p.test.num_inputs && p.train.num_outputs == p.test.num_outputs &&
                p.train.num_inputs > 0 && p.train.num_outputs > 0,
            "selection: problem '" + p.name + "': training and test sets differ in width");
    SelectionProblemInfo info;
    info.name = p.name;
    info.description = p.description;
    info.inputs = p.train.num_inputs;
    info.outputs = p.train.num_outputs;
    info.train_size = static_cast<long>(p.train.size());
    info.test_size = static_cast<long>(p.test.size());
    info.data_fingerprint = DataFingerprint(p.train, p.test);
    plan.problems.push_back(std::move(info));
  }
  auto add = [&plan](SelectionCellSpec c) {
    c.index = static_cast<int>(plan.cells.size());
    c.fingerprint = CellFingerprint(plan.options, c, plan.problems[c.problem].data_fingerprint);
    plan.cells.push_back(std::move(c));
  };
  for (int p = 0; p < static_cast<int>(problems.size()); ++p) {
    for (nn::Algorithm a : options.methods) {
      SelectionCellSpec c;
      c.grid = SelectionGrid::kMethod;
      c.problem = p;
      c.algorithm = a;
      c.hidden = options.method_hidden;
      c.output = options.method_output;
      c.id = "method-" + problems[p].name + "-" + std::string(nn::AlgorithmName(a));
      add(std::move(c));
    }
  }
  for (int p = 0; p < static_cast<int>(problems.size()); ++p) {
    for (nn::Activation h : options.hidden_activations) {
      for (nn::Activation o : options.output_activations) {
        SelectionCellSpec c;
        c.grid = SelectionGrid::kActivation;
        c.problem = p;
        c.algorithm = options.activation_algorithm;
        c.hidden = h;
        c.output = o;
        c.id = "activation-" + problems[p].name + "-" + std::string(nn::ActivationName(h)) + "-" +
               std::string(nn::ActivationName(o));
        add(std::move(c));
      }
    }
  }
  Require(!plan.cells.empty(), "selection: the grid is empty (no methods, no activations)");
  return plan;
}

json SelectionPlan::ToJson() const {
  json j{{"format", kPlanFormat}, {"settings", OptionsToJson(options)}};
  json ps = json::array();
  for (const auto& p : problems) {
    ps.push_back(json{{"name", p.name},
                      {"description", p.description},
                      {"inputs", p.inputs},
                      {"outputs", p.outputs},
                      {"train_size", p.train_size},
                      {"test_size", p.test_size},
                      {"layers", json::array({p.inputs, options.hidden_neurons, p.outputs})},
                      {"data_fingerprint", p.data_fingerprint}});
  }
  j["problems"] = ps;
  json sk = json::array();
  for (const auto& s : skipped) {
    sk.push_back(json{{"index", static_cast<int>(s.activation)},
                      {"function", std::string(nn::ActivationName(s.activation))},
                      {"reason", s.reason}});
  }
  j["skipped_activations"] = sk;
  json cs = json::array();
  for (const auto& c : cells) cs.push_back(CellKeyJson(*this, c));
  j["cells"] = cs;
  return j;
}

SelectionPlan SelectionPlan::FromJson(const json& j, const std::string& origin) {
  try {
    Require(j.is_object() && j.value("format", "") == kPlanFormat,
            origin + ": not an annloc selection plan (format '" + kPlanFormat + "')");
    SelectionPlan plan;
    plan.options = OptionsFromJson(j.at("settings"), origin);
    for (const auto& p : j.at("problems")) {
      SelectionProblemInfo info;
      info.name = p.at("name").get<std::string>();
      info.description = p.at("description").get<std::string>();
      info.inputs = p.at("inputs").get<int>();
      info.outputs = p.at("outputs").get<int>();
      info.train_size = p.at("train_size").get<long>();
      info.test_size = p.at("test_size").get<long>();
      info.data_fingerprint = p.at("data_fingerprint").get<std::string>();
      plan.problems.push_back(std::move(info));
    }
    for (const auto& s : j.at("skipped_activations")) {
      plan.skipped.push_back({ActivationOrThrow(s.at("function").get<std::string>(), origin),
                              s.at("reason").get<std::string>()});
    }
    for (const auto& c : j.at("cells")) {
      SelectionCellSpec cell;
      cell.index = c.at("index").get<int>();
      cell.id = c.at("id").get<std::string>();
      const std::string grid = c.at("grid").get<std::string>();
      Require(grid == "method" || grid == "activation", origin + ": bad grid '" + grid + "'");
      cell.grid = grid == "method" ? SelectionGrid::kMethod : SelectionGrid::kActivation;
      const std::string problem = c.at("problem").get<std::string>();
      cell.problem = -1;
      for (size_t i = 0; i < plan.problems.size(); ++i) {
        if (plan.problems[i].name == problem) cell.problem = static_cast<int>(i);
      }
      Require(cell.problem >= 0, origin + ": cell of unknown problem '" + problem + "'");
      cell.algorithm = AlgorithmOrThrow(c.at("method").get<std::string>(), origin);
      cell.hidden = ActivationOrThrow(c.at("hidden").get<std::string>(), origin);
      cell.output = ActivationOrThrow(c.at("output").get<std::string>(), origin);
      cell.fingerprint = c.at("fingerprint").get<std::string>();
      Require(cell.index == static_cast<int>(plan.cells.size()), origin + ": cells out of order");
      plan.cells.push_back(std::move(cell));
    }
    return plan;
  } catch (const json::exception& e) {
    throw InputError(origin + ": malformed selection plan: " + e.what());
  }
}

void ParseShard(const std::string& text, int* index, int* count) {
  const auto slash = text.find('/');
  int i = 0, n = 0;
  bool ok = slash != std::string::npos && slash > 0 && slash + 1 < text.size();
  if (ok) {
    const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
    auto digits = [](const std::string& s) {
      return s.size() <= 7 && std::all_of(s.begin(), s.end(), [](char c) {
               return std::isdigit(static_cast<unsigned char>(c));
             });
    };
    ok = digits(a) && digits(b);
    if (ok) {
      i = std::stoi(a);
      n = std::stoi(b);
      ok = n >= 1 && i >= 1 && i <= n;
    }
  }
  Require(ok, "shard '" + text + "': expected I/N with 1 <= I <= N (e.g. 2/8)");
  *index = i;
  *count = n;
}

// ---------------------------------------------------------------------------
// Training one cell.

json ComputeSelectionCell(const SelectionPlan& plan, const SelectionCellSpec& cell,
                          const SelectionProblem& problem) {
  const SelectionOptions& o = plan.options;
  json per_seed = json::array();
  std::vector<double> train_fann, train_mse, test_fann, test_mse, best_epoch, best_test;
  int n_nan = 0, n_div = 0;
  for (int k = 0; k < o.seeds; ++k) {
    const uint64_t s = DeriveSeed(o.seed, static_cast<uint64_t>(k));
    Rng rng(s);
    nn::NetworkOptions no;
    no.layers = {problem.train.num_inputs, o.hidden_neurons, problem.train.num_outputs};
    no.hidden_activation = cell.hidden;
    no.output_activation = cell.output;
    no.hidden_steepness = o.steepness;
    no.output_steepness = o.steepness;
    nn::TrainerOptions to;
    to.algorithm = cell.algorithm;
    to.max_epochs = o.epochs;
    to.seed = DeriveSeed(s, 1);
    to.threads = 1;
    nn::Trainer trainer(nn::Network::Create(no, rng), to);

    double first_mse = kNaN, best = std::numeric_limits<double>::infinity();
    int best_e = 0, epochs_run = 0;
    bool nan = false;
    for (int e = 1; e <= o.epochs; ++e) {
      const nn::EpochStats st = trainer.TrainEpoch(problem.train);
      epochs_run = e;
      if (e == 1) first_mse = st.mse;
      if (!std::isfinite(st.mse)) {
        nan = true;
        break;
      }
      const nn::TestResult t = nn::Evaluate(trainer.network(), problem.test);
      if (!std::isfinite(t.mse)) {
        nan = true;
        break;
      }
      if (t.mse < best) {
        best = t.mse;
        best_e = e;
      }
    }
    const nn::TestResult fr = nn::Evaluate(trainer.network(), problem.train);
    const nn::TestResult ft = nn::Evaluate(trainer.network(), problem.test);
    nan = nan || !std::isfinite(fr.mse) || !std::isfinite(ft.mse) || !std::isfinite(fr.mse_fann) ||
          !std::isfinite(ft.mse_fann);
    std::string status = "ok";
    if (nan) {
      status = "nan";
      ++n_nan;
    } else if (fr.mse > o.divergence_factor * first_mse) {
      status = "diverged";
      ++n_div;
    }
    const double v_tf = nan ? kNaN : fr.mse_fann, v_t = nan ? kNaN : fr.mse;
    const double v_sf = nan ? kNaN : ft.mse_fann, v_s = nan ? kNaN : ft.mse;
    per_seed.push_back(json{{"seed", std::to_string(s)},
                            {"status", status},
                            {"epochs_run", epochs_run},
                            {"first_epoch_mse", Num(first_mse)},
                            {"train_mse_fann", Num(v_tf)},
                            {"train_mse", Num(v_t)},
                            {"test_mse_fann", Num(v_sf)},
                            {"test_mse", Num(v_s)},
                            {"best_epoch", best_e},
                            {"best_test_mse", Num(best_e > 0 ? best : kNaN)}});
    train_fann.push_back(v_tf);
    train_mse.push_back(v_t);
    test_fann.push_back(v_sf);
    test_mse.push_back(v_s);
    if (!nan && best_e > 0) {
      best_epoch.push_back(best_e);
      best_test.push_back(best);
    }
  }
  json j = CellKeyJson(plan, cell);
  j["format"] = kCellFormat;
  j["status"] = n_nan ? "nan" : (n_div ? "diverged" : "ok");
  j["seeds"] = o.seeds;
  j["seeds_ok"] = o.seeds - n_nan - n_div;
  j["seeds_nan"] = n_nan;
  j["seeds_diverged"] = n_div;
  j["train_mse_fann"] = Num(MedianOf(train_fann));
  j["train_mse"] = Num(MedianOf(train_mse));
  j["test_mse_fann"] = Num(MedianOf(test_fann));
  j["test_mse"] = Num(MedianOf(test_mse));
  j["best_epoch"] = Num(MedianOf(best_epoch));
  j["best_test_mse"] = Num(MedianOf(best_test));
  j["per_seed"] = per_seed;
  return j;
}

// ---------------------------------------------------------------------------
// Running.

SelectionSummary RunSelection(const SelectionPlan& plan,
                              const std::vector<SelectionProblem>& problems,
                              const SelectionRunOptions& run, const fs::path& out_dir) {
  Require(run.threads >= 1 && run.threads <= 256, "selection: threads must be in [1, 256]");
  Require(run.shard_count >= 1 && run.shard_index >= 1 && run.shard_index <= run.shard_count,
          "selection: shard must be I/N with 1 <= I <= N");
  Require(problems.size() == plan.problems.size(), "selection: the problems do not match the plan");
  for (size_t i = 0; i < problems.size(); ++i) {
    Require(problems[i].name == plan.problems[i].name &&
                DataFingerprint(problems[i].train, problems[i].test) ==
                    plan.problems[i].data_fingerprint,
            "selection: problem '" + problems[i].name + "' does not match the plan");
  }
  io::EnsureDirectory(out_dir / "cells");
  io::WriteJsonFile(out_dir / "plan.json", plan.ToJson());

  std::vector<const SelectionCellSpec*> todo;
  long existing = 0;
  for (const SelectionCellSpec& c : plan.cells) {
    if (c.index % run.shard_count != run.shard_index - 1) continue;
    if (ReadValidCell(CellPath(out_dir, c), c)) {
      ++existing;
    } else {
      todo.push_back(&c);
    }
  }
  const long limit = run.max_cells < 0 ? static_cast<long>(todo.size())
                                       : std::min<long>(run.max_cells, todo.size());
  log::Infof(
      "selection: %zu cells in the grid, %ld in this shard already done, %ld to train (shard "
      "%d/%d, %d threads, seed %llu)",
      plan.cells.size(), existing, limit, run.shard_index, run.shard_count, run.threads,
      static_cast<unsigned long long>(plan.options.seed));

  const auto start = std::chrono::steady_clock::now();
  std::atomic<long> next{0};
  std::atomic<bool> stop{false};
  std::mutex mu;
  long done = 0;
  std::exception_ptr error;
  std::optional<Progress> progress;
  if (run.progress) progress.emplace("selection cells", limit);
  auto worker = [&] {
    while (!stop.load()) {
      const long i = next.fetch_add(1);
      if (i >= limit) return;
      const SelectionCellSpec& c = *todo[i];
      try {
        const json result = ComputeSelectionCell(plan, c, problems[c.problem]);
        io::WriteJsonFile(CellPath(out_dir, c), result);
        std::lock_guard<std::mutex> lock(mu);
        ++done;
        if (progress) progress->Update(done, c.id);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
        stop.store(true);
      }
    }
  };
  const int nthreads = static_cast<int>(std::min<long>(run.threads, std::max(1L, limit)));
  std::vector<std::thread> pool;
  for (int t = 1; t < nthreads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (progress) progress->Finish();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (error) std::rethrow_exception(error);

  SelectionSummary summary;
  if (run.render) {
    summary = RenderSelection(plan, out_dir);
  } else {
    summary.cells_total = static_cast<long>(plan.cells.size());
  }
  summary.cells_computed = done;
  summary.cells_skipped_existing = existing;
  summary.compute_seconds = seconds;
  return summary;
}

// ---------------------------------------------------------------------------
// Rendering.

SelectionSummary RenderSelection(const SelectionPlan& plan, const fs::path& out_dir) {
  SelectionSummary summary;
  const SelectionOptions& o = plan.options;
  std::vector<json> cells;
  cells.reserve(plan.cells.size());
  long done = 0;
  for (const SelectionCellSpec& c : plan.cells) {
    auto j = ReadValidCell(CellPath(out_dir, c), c);
    if (j) {
      ++done;
      j->erase("format");
      cells.push_back(std::move(*j));
    } else {
      json m = CellKeyJson(plan, c);
      m["status"] = "missing";
      cells.push_back(std::move(m));
    }
  }
  summary.cells_total = static_cast<long>(plan.cells.size());
  summary.cells_done = done;
  summary.complete = done == summary.cells_total;

  // Lookup: (grid, problem, method) and (problem, hidden, output).
  std::map<std::pair<int, nn::Algorithm>, const json*> method_cells;
  std::map<std::tuple<int, nn::Activation, nn::Activation>, const json*> act_cells;
  for (size_t i = 0; i < plan.cells.size(); ++i) {
    const SelectionCellSpec& c = plan.cells[i];
    if (c.grid == SelectionGrid::kMethod) {
      method_cells[{c.problem, c.algorithm}] = &cells[i];
    } else {
      act_cells[{c.problem, c.hidden, c.output}] = &cells[i];
    }
  }

  json sel{{"format", kSelectionFormat}};
  json plan_json = plan.ToJson();
  sel["settings"] = plan_json["settings"];
  sel["problems"] = plan_json["problems"];
  sel["skipped_activations"] = plan_json["skipped_activations"];
  json index_json = json::array();
  for (nn::Activation a : nn::AllActivations()) {
    const bool h = std::find(o.hidden_activations.begin(), o.hidden_activations.end(), a) !=
                   o.hidden_activations.end();
    const bool out = std::find(o.output_activations.begin(), o.output_activations.end(), a) !=
                     o.output_activations.end();
    index_json.push_back(json{{"index", static_cast<int>(a)},
                              {"function", std::string(nn::ActivationName(a))},
                              {"hidden", h},
                              {"output", out}});
  }
  sel["activation_index"] = index_json;
  json mg = json::array(), ag = json::array();
  for (size_t i = 0; i < plan.cells.size(); ++i) {
    (plan.cells[i].grid == SelectionGrid::kMethod ? mg : ag).push_back(cells[i]);
  }
  sel["method_grid"] = mg;
  sel["activation_grid"] = ag;
  sel["cells_total"] = summary.cells_total;
  sel["cells_done"] = summary.cells_done;
  sel["complete"] = summary.complete;

  io::Report md("Training method and activation function selection");
  md.Paragraph("The grids of the thesis' Appendix A (Tables A.1-A.7): the MSE after " +
               std::to_string(o.epochs) + " epochs, median over " + std::to_string(o.seeds) +
               " seeds (base seed " + std::to_string(o.seed) + "), network inputs-" +
               std::to_string(o.hidden_neurons) +
               "-outputs. Marks: * best cell (lowest median among cells with status ok), "
               "† some seed diverged (final training MSE above " +
               FormatMse(o.divergence_factor) +
               " x the untrained MSE), NaN: the MSE became non-finite, -: not computed yet.");
  if (!summary.complete) {
    md.Paragraph("Incomplete: " + std::to_string(done) + " of " +
                 std::to_string(summary.cells_total) + " cells are done.");
  }
  {
    io::ReportTable t;
    t.caption = "Problems";
    t.header = {"problem", "network", "train samples", "test samples", "description"};
    for (const auto& p : plan.problems) {
      t.rows.push_back({p.name,
                        std::to_string(p.inputs) + "-" + std::to_string(o.hidden_neurons) + "-" +
                            std::to_string(p.outputs),
                        std::to_string(p.train_size), std::to_string(p.test_size), p.description});
    }
    md.Table(t);
    summary.tables.push_back(t);
  }

  const fs::path fig_dir = out_dir / "figures";
  auto add_heatmap = [&](io::HeatmapSpec spec, const std::string& stem,
                         const std::string& caption) {
    spec.log_color = AllPositive(spec.values);
    // Outline the table's best cells (status ok) only: none when no cell is ok.
    if (spec.marked.empty()) spec.best = io::HeatmapSpec::Best::kNone;
    io::EnsureDirectory(fig_dir);
    io::FigureFiles f = io::WriteHeatmap(spec, fig_dir / (stem + ".png"));
    md.Figure(f.png, caption);
    summary.figures.emplace_back(f, caption);
  };

  json best = json::object();
  // Grid 1: training methods (Tables A.1-A.3).
  if (!o.methods.empty()) {
    md.Section("Training methods (Tables A.1-A.3)");
    const std::string fixed = "hidden " + std::string(nn::ActivationName(o.method_hidden)) +
                              ", output " + std::string(nn::ActivationName(o.method_output)) +
                              ", steepness " + FormatMse(o.steepness);
    json best_m = json::object();
    io::HeatmapSpec h_train, h_test;
    for (io::HeatmapSpec* h : {&h_train, &h_test}) {
      h->x_label = "problem";
      h->y_label = "training method";
      h->value_format = "%.3g";
      for (auto a : o.methods) h->row_labels.push_back(std::string(nn::AlgorithmName(a)));
      for (const auto& p : plan.problems) h->column_labels.push_back(p.name);
      h->values.assign(o.methods.size(), std::vector<double>(plan.problems.size(), kNaN));
      h->height = std::max(400, 80 + 50 * static_cast<int>(o.methods.size()));
    }
    h_train.title = "Training MSE (FANN) after " + std::to_string(o.epochs) + " epochs";
    h_train.value_label = "FANN MSE";
    h_test.title = "Test MSE after " + std::to_string(o.epochs) + " epochs";
    h_test.value_label = "test MSE";
    for (int p = 0; p < static_cast<int>(plan.problems.size()); ++p) {
      std::vector<const json*> row;
      for (auto a : o.methods) row.push_back(method_cells[{p, a}]);
      const int bt = BestIndex(row, "train_mse_fann"), bs = BestIndex(row, "test_mse");
      if (bt >= 0) h_train.marked.emplace_back(bt, p);
      if (bs >= 0) h_test.marked.emplace_back(bs, p);
      io::ReportTable t;
      t.caption = "The MSE after " + std::to_string(o.epochs) +
                  " epochs using each training method for " + plan.problems[p].name + " (" + fixed +
                  ")";
      t.header = {"method", "train MSE (FANN)", "train MSE", "test MSE", "best epoch", "status"};
      for (size_t m = 0; m < row.size(); ++m) {
        const json& c = *row[m];
        const double be = NumOf(c, "best_epoch");
        t.rows.push_back({std::string(nn::AlgorithmName(o.methods[m])),
                          CellText(c, "train_mse_fann", static_cast<int>(m) == bt),
                          CellText(c, "train_mse", false),
                          CellText(c, "test_mse", static_cast<int>(m) == bs),
                          std::isfinite(be) ? io::FormatNumber(be) : "-", StatusText(c)});
        h_train.values[m][p] = NumOf(c, "train_mse_fann");
        h_test.values[m][p] = NumOf(c, "test_mse");
      }
      md.Table(t);
      summary.tables.push_back(t);
      json b = json::object();
      b["by_train_mse_fann"] =
          bt >= 0 ? json(std::string(nn::AlgorithmName(o.methods[bt]))) : json(nullptr);
      b["by_test_mse"] =
          bs >= 0 ? json(std::string(nn::AlgorithmName(o.methods[bs]))) : json(nullptr);
      best_m[plan.problems[p].name] = b;
    }
    best["method"] = best_m;
    // The heatmaps outline the best method of each problem (column), the
    // cell marked * in that problem's table.
    add_heatmap(h_train, "method_train_mse_fann",
                "Training MSE (FANN's, halved errors for symmetric outputs) after " +
                    std::to_string(o.epochs) + " epochs per training method and problem, " +
                    "median over " + std::to_string(o.seeds) + " seeds (" + fixed +
                    "); the best method of each problem (lowest among cells with "
                    "status ok) is outlined.");
    add_heatmap(h_test, "method_test_mse",
                "Conventional test MSE after " + std::to_string(o.epochs) +
                    " epochs per training method and problem, median over " +
                    std::to_string(o.seeds) +
                    " seeds; the best method of each problem (lowest among cells with "
                    "status ok) is outlined.");
  }

  // Grid 2: activation functions (Tables A.4-A.7).
  if (!o.hidden_activations.empty() && !o.output_activations.empty()) {
    md.Section("Activation functions (Tables A.4-A.7)");
    {
      io::ReportTable t;
      t.caption = "The index of activation functions (FANN's numbers)";
      t.header = {"index", "function", "hidden", "output"};
      std::map<nn::Activation, std::string> reason;
      for (const auto& s : plan.skipped) reason[s.activation] = s.reason;
      for (const json& e : index_json) {
        const auto a = static_cast<nn::Activation>(e["index"].get<int>());
        const std::string skip = reason.count(a) ? "skipped: " + reason[a] : "not selected";
        t.rows.push_back({std::to_string(e["index"].get<int>()), e["function"].get<std::string>(),
                          e["hidden"].get<bool>() ? "yes" : skip,
                          e["output"].get<bool>() ? "yes" : skip});
      }
      md.Table(t);
      summary.tables.push_back(t);
    }
    json best_a = json::object();
    for (int p = 0; p < static_cast<int>(plan.problems.size()); ++p) {
      const std::string& pname = plan.problems[p].name;
      std::vector<const json*> flat;
      for (auto h : o.hidden_activations) {
        for (auto out : o.output_activations) flat.push_back(act_cells[{p, h, out}]);
      }
      const int bt = BestIndex(flat, "train_mse_fann"), bs = BestIndex(flat, "test_mse");
      const size_t ncol = o.output_activations.size();
      json b = json::object();
      auto pair_json = [&](int i) {
        if (i < 0) return json(nullptr);
        return json{{"hidden", std::string(nn::ActivationName(o.hidden_activations[i / ncol]))},
                    {"output", std::string(nn::ActivationName(o.output_activations[i % ncol]))},
                    {"train_mse_fann", flat[i]->at("train_mse_fann")},
                    {"test_mse", flat[i]->at("test_mse")}};
      };
      b["by_train_mse_fann"] = pair_json(bt);
      b["by_test_mse"] = pair_json(bs);
      best_a[pname] = b;
      for (int kind = 0; kind < 2; ++kind) {
        const char* key = kind == 0 ? "train_mse_fann" : "test_mse";
        const int bi = kind == 0 ? bt : bs;
        io::ReportTable t;
        t.caption = std::string(kind == 0 ? "The training MSE (FANN)" : "The test MSE") +
                    " after " + std::to_string(o.epochs) +
                    " epochs using each activation function combination for " + pname +
                    " (row: hidden layer function, column: output layer function; " +
                    std::string(nn::AlgorithmName(o.activation_algorithm)) + ")";
        t.header = {"hidden \\ output"};
        for (auto out : o.output_activations) {
          t.header.push_back(std::to_string(static_cast<int>(out)));
        }
        io::HeatmapSpec h;
        if (bi >= 0) {
          h.marked.emplace_back(bi / static_cast<int>(ncol), bi % static_cast<int>(ncol));
        }
        h.title = pname + ": " + (kind == 0 ? "training MSE (FANN)" : "test MSE") + " after " +
                  std::to_string(o.epochs) + " epochs";
        h.x_label = "output layer function";
        h.y_label = "hidden layer function";
        h.value_label = kind == 0 ? "FANN MSE" : "test MSE";
        h.value_format = "%.2g";
        h.width = std::max(800, 300 + 75 * static_cast<int>(ncol));
        h.height = std::max(600, 250 + 45 * static_cast<int>(o.hidden_activations.size()));
        for (auto out : o.output_activations) {
          h.column_labels.push_back(std::to_string(static_cast<int>(out)) + " " +
                                    std::string(nn::ActivationName(out)));
        }
        for (size_t r = 0; r < o.hidden_activations.size(); ++r) {
          const auto hid = o.hidden_activations[r];
          h.row_labels.push_back(std::to_string(static_cast<int>(hid)) + " " +
                                 std::string(nn::ActivationName(hid)));
          std::vector<std::string> row{std::to_string(static_cast<int>(hid))};
          std::vector<double> vals;
          for (size_t c = 0; c < ncol; ++c) {
            const int i = static_cast<int>(r * ncol + c);
            row.push_back(CellText(*flat[i], key, i == bi));
            vals.push_back(NumOf(*flat[i], key));
          }
          t.rows.push_back(std::move(row));
          h.values.push_back(std::move(vals));
        }
        md.Table(t);
        summary.tables.push_back(t);
        add_heatmap(h, "activation_" + pname + "_" + key,
                    std::string(kind == 0 ? "Training MSE (FANN's)" : "Conventional test MSE") +
                        " of " + pname + " after " + std::to_string(o.epochs) +
                        " epochs per hidden (row) x output (column) activation function, "
                        "trained with " +
                        std::string(nn::AlgorithmName(o.activation_algorithm)) + ", median over " +
                        std::to_string(o.seeds) +
                        " seeds; the best cell (lowest among cells with status ok, * in the "
                        "table) is outlined, n/a: no finite result.");
      }
    }
    best["activation"] = best_a;
  }
  if (!plan.skipped.empty()) {
    std::vector<std::string> items;
    for (const auto& s : plan.skipped) {
      items.push_back(std::to_string(static_cast<int>(s.activation)) + " " +
                      std::string(nn::ActivationName(s.activation)) + ": " + s.reason);
    }
    md.Section("Skipped activation functions");
    md.List(items);
  }
  sel["best"] = best;
  io::WriteJsonFile(out_dir / "selection.json", sel);
  md.Write(out_dir, "selection.md", "");
  summary.selection = std::move(sel);
  return summary;
}

SelectionSummary MergeSelection(const std::vector<fs::path>& dirs, const fs::path& out_dir) {
  Require(!dirs.empty(), "selection --merge: no directories given");
  std::optional<SelectionPlan> plan;
  std::string plan_text;
  for (const fs::path& d : dirs) {
    const fs::path p = d / "plan.json";
    Require(fs::is_regular_file(p),
            "selection --merge: '" + p.string() + "' does not exist (not a selection output?)");
    SelectionPlan dp = SelectionPlan::FromJson(io::ReadJsonFile(p), p.string());
    const std::string text = dp.ToJson().dump();
    if (!plan) {
      plan = std::move(dp);
      plan_text = text;
    } else {
      Require(text == plan_text, "selection --merge: '" + p.string() +
                                     "' is a different grid (settings, problems or data) "
                                     "than '" +
                                     (dirs[0] / "plan.json").string() + "'");
    }
  }
  // Read everything before writing, so out_dir may be one of the inputs.
  std::vector<std::optional<json>> found(plan->cells.size());
  for (const fs::path& d : dirs) {
    for (const SelectionCellSpec& c : plan->cells) {
      if (!found[c.index]) found[c.index] = ReadValidCell(CellPath(d, c), c);
    }
  }
  io::EnsureDirectory(out_dir / "cells");
  io::WriteJsonFile(out_dir / "plan.json", plan->ToJson());
  for (const SelectionCellSpec& c : plan->cells) {
    if (found[c.index]) io::WriteJsonFile(CellPath(out_dir, c), *found[c.index]);
  }
  return RenderSelection(*plan, out_dir);
}

}  // namespace annloc
