#include "annloc/learned/selection.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <utility>

#include "annloc/common/error.h"
#include "annloc/common/hash.h"
#include "annloc/common/random.h"
#include "annloc/nn/network.h"

namespace annloc {
namespace {

using nlohmann::json;

constexpr const char* kPlanFormat = "annloc-selection-plan 1";
constexpr const char* kCellFormat = "annloc-selection-cell 1";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A number, or null when it is not finite (so the files need no
// "non_finite" bookkeeping and read back identically).
json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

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

}  // namespace

std::string SelectionGridName(SelectionGrid g) {
  return g == SelectionGrid::kMethod ? "method" : "activation";
}

std::string SelectionHash(const std::string& bytes) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(Fnv1a64Of(bytes)));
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

std::string SelectionDataFingerprint(const nn::TrainData& train, const nn::TrainData& test) {
  return DataFingerprint(train, test);
}

nlohmann::json SelectionCellKeyJson(const SelectionPlan& plan, const SelectionCellSpec& cell) {
  return CellKeyJson(plan, cell);
}

bool IsSelectionCellResult(const nlohmann::json& j, const SelectionCellSpec& cell) {
  return j.is_object() && j.value("format", "") == kCellFormat && j.value("id", "") == cell.id &&
         j.value("fingerprint", "") == cell.fingerprint && j.contains("status");
}

}  // namespace annloc
