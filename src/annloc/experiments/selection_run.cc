#include "annloc/experiments/selection_run.h"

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

constexpr const char* kSelectionFormat = "annloc-selection 1";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double NumOf(const json& j, const char* key) {
  const auto it = j.find(key);
  return (it != j.end() && it->is_number()) ? it->get<double>() : kNaN;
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
    if (IsSelectionCellResult(j, c)) return j;
  } catch (const InputError&) {
  }
  return std::nullopt;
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
                SelectionDataFingerprint(problems[i].train, problems[i].test) ==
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
      json m = SelectionCellKeyJson(plan, c);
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
