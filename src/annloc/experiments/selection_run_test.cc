#include "annloc/experiments/selection_run.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/report.h"
#include "annloc/learned/selection_test_helpers.h"

namespace annloc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;

using selection_testing::TinySelectionOptions;
using selection_testing::TinySelectionProblem;

class SelectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("ANNLOC_GNUPLOT", "", 1);  // no rendering: data + scripts only
    dir_ = fs::temp_directory_path() /
           ("annloc_selection_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    problems_ = {TinySelectionProblem("alpha", 1), TinySelectionProblem("beta", 2)};
    plan_ = MakeSelectionPlan(problems_, TinySelectionOptions());
  }
  void TearDown() override { fs::remove_all(dir_); }

  SelectionSummary Run(const std::string& sub, int threads = 1, long max_cells = -1,
                       int shard_index = 1, int shard_count = 1) {
    SelectionRunOptions run;
    run.threads = threads;
    run.max_cells = max_cells;
    run.shard_index = shard_index;
    run.shard_count = shard_count;
    run.progress = false;
    return RunSelection(plan_, problems_, run, dir_ / sub);
  }
  std::string Selection(const std::string& sub) {
    return io::ReadFile(dir_ / sub / "selection.json");
  }

  fs::path dir_;
  std::vector<SelectionProblem> problems_;
  SelectionPlan plan_;
};

TEST_F(SelectionTest, TinyGridRunsEndToEnd) {
  const SelectionSummary s = Run("full", 2);
  EXPECT_TRUE(s.complete);
  EXPECT_EQ(s.cells_total, 12);
  EXPECT_EQ(s.cells_computed, 12);
  const json sel = io::ReadJsonFile(dir_ / "full" / "selection.json");
  EXPECT_TRUE(sel["complete"].get<bool>());
  ASSERT_EQ(sel["method_grid"].size(), 4u);
  ASSERT_EQ(sel["activation_grid"].size(), 8u);
  for (const json& c : sel["activation_grid"]) {
    ASSERT_NE(c["status"], "missing") << c.dump();
    ASSERT_EQ(c["per_seed"].size(), 2u);
    if (c["status"] == "nan") continue;
    const double tf = c["train_mse_fann"].get<double>(), t = c["train_mse"].get<double>();
    EXPECT_GT(t, 0.0);
    // FANN halves the errors of symmetric outputs: a quarter of the MSE.
    if (c["output"] == "SIGMOID_SYMMETRIC") {
      EXPECT_NEAR(tf, 0.25 * t, 1e-6 + 1e-4 * t);
    } else {
      EXPECT_NEAR(tf, t, 1e-6 + 1e-4 * t);
    }
    EXPECT_GE(c["best_epoch"].get<double>(), 1.0);
    EXPECT_LE(c["best_epoch"].get<double>(), 15.0);
    EXPECT_LE(c["best_test_mse"].get<double>(), c["test_mse"].get<double>() + 1e-12);
  }
  // The medians are the medians of the per-seed values (2 seeds: the mean).
  const json& c0 = sel["method_grid"][0];
  if (c0["status"] == "ok") {
    const double a = c0["per_seed"][0]["train_mse"], b = c0["per_seed"][1]["train_mse"];
    EXPECT_DOUBLE_EQ(c0["train_mse"].get<double>(), 0.5 * (a + b));
  }
  // Best cells are named per problem and grid.
  EXPECT_TRUE(sel["best"]["method"]["alpha"].contains("by_test_mse"));
  EXPECT_TRUE(sel["best"]["activation"]["beta"].contains("by_train_mse_fann"));
  // Tables (problems, 2 method tables, index, 2 x 2 activation tables) and
  // heatmap scripts (2 method + 2 x 2 activation).
  EXPECT_EQ(s.tables.size(), 1u + 2u + 1u + 4u);
  ASSERT_EQ(s.figures.size(), 6u);
  for (const auto& [f, caption] : s.figures) {
    EXPECT_TRUE(fs::exists(f.script)) << f.script;
    EXPECT_TRUE(fs::exists(f.data)) << f.data;
    EXPECT_FALSE(caption.empty());
  }
  // The method heatmaps outline each problem's (column's) best method, the
  // activation heatmaps the problem's best pair.
  const std::vector<std::string> methods = {"rprop", "batch"};
  const std::vector<std::string> problems = {"alpha", "beta"};
  const std::string method_gp = io::ReadFile(dir_ / "full" / "figures" / "method_test_mse.gp");
  int outlined = 0;
  for (int c = 0; c < 2; ++c) {
    const json& b = sel["best"]["method"][problems[c]]["by_test_mse"];
    if (b.is_null()) continue;
    const int r = b == methods[0] ? 0 : 1;
    ++outlined;
    EXPECT_THAT(method_gp, HasSubstr("rectangle from " + io::FormatNumber(c - 0.48) + "," +
                                     io::FormatNumber(r - 0.48) + " to"));
  }
  EXPECT_GT(outlined, 0);
  EXPECT_THAT(method_gp, HasSubstr("set object " + std::to_string(outlined) + " rectangle"));
  EXPECT_THAT(method_gp, Not(HasSubstr("set object " + std::to_string(outlined + 1) + " ")));
  const json& ba = sel["best"]["activation"]["beta"]["by_test_mse"];
  if (!ba.is_null()) {
    const std::vector<std::string> funcs = {"SIGMOID_SYMMETRIC", "LINEAR"};  // rows
    const std::vector<std::string> outs = {"LINEAR", "SIGMOID_SYMMETRIC"};   // columns
    const int r = ba["hidden"] == funcs[0] ? 0 : 1, c = ba["output"] == outs[0] ? 0 : 1;
    EXPECT_THAT(io::ReadFile(dir_ / "full" / "figures" / "activation_beta_test_mse.gp"),
                HasSubstr("set object 1 rectangle from " + io::FormatNumber(c - 0.48) + "," +
                          io::FormatNumber(r - 0.48) + " to"));
  }
  const std::string md = io::ReadFile(dir_ / "full" / "selection.md");
  EXPECT_THAT(md, HasSubstr("hidden \\ output"));
  EXPECT_THAT(md, HasSubstr("The index of activation functions"));
  EXPECT_THAT(md, HasSubstr(" *"));  // a best cell is marked
}

TEST_F(SelectionTest, SameResultRegardlessOfThreads) {
  Run("one", 1);
  Run("three", 3);
  EXPECT_EQ(Selection("one"), Selection("three"));
}

TEST_F(SelectionTest, KilledRunResumesToTheSameResult) {
  Run("full", 1);
  // "Kill" after 5 cells (with 2 threads), then rerun.
  const SelectionSummary part = Run("resumed", 2, 5);
  EXPECT_FALSE(part.complete);
  EXPECT_EQ(part.cells_done, 5);
  const json partial = io::ReadJsonFile(dir_ / "resumed" / "selection.json");
  EXPECT_FALSE(partial["complete"].get<bool>());
  int missing = 0;
  for (const char* g : {"method_grid", "activation_grid"}) {
    for (const json& c : partial[g]) missing += c["status"] == "missing";
  }
  EXPECT_EQ(missing, 7);
  const SelectionSummary rest = Run("resumed", 2);
  EXPECT_EQ(rest.cells_skipped_existing, 5);
  EXPECT_EQ(rest.cells_computed, 7);
  EXPECT_TRUE(rest.complete);
  EXPECT_EQ(Selection("resumed"), Selection("full"));
  // A third run trains nothing.
  EXPECT_EQ(Run("resumed", 2).cells_computed, 0);
  // A corrupt or stale cell file is recomputed, not trusted.
  io::WriteFileAtomic(dir_ / "resumed" / "cells" / (plan_.cells[3].id + ".json"), "{oops");
  json stale = io::ReadJsonFile(dir_ / "resumed" / "cells" / (plan_.cells[4].id + ".json"));
  stale["fingerprint"] = "0000000000000000";
  io::WriteJsonFile(dir_ / "resumed" / "cells" / (plan_.cells[4].id + ".json"), stale);
  EXPECT_EQ(Run("resumed", 1).cells_computed, 2);
  EXPECT_EQ(Selection("resumed"), Selection("full"));
}

TEST_F(SelectionTest, ShardsMergeToTheUnshardedRun) {
  Run("full", 1);
  const SelectionSummary s1 = Run("shard1", 1, -1, 1, 2);
  const SelectionSummary s2 = Run("shard2", 2, -1, 2, 2);
  EXPECT_EQ(s1.cells_computed, 6);  // even indices
  EXPECT_EQ(s2.cells_computed, 6);  // odd indices
  EXPECT_FALSE(s1.complete);
  EXPECT_TRUE(fs::exists(dir_ / "shard1" / "cells" / (plan_.cells[0].id + ".json")));
  EXPECT_FALSE(fs::exists(dir_ / "shard1" / "cells" / (plan_.cells[1].id + ".json")));
  const SelectionSummary m = MergeSelection({dir_ / "shard1", dir_ / "shard2"}, dir_ / "merged");
  EXPECT_TRUE(m.complete);
  EXPECT_EQ(Selection("merged"), Selection("full"));
  // Merging into one of the inputs works too.
  MergeSelection({dir_ / "shard1", dir_ / "shard2"}, dir_ / "shard1");
  EXPECT_EQ(Selection("shard1"), Selection("full"));
}

TEST_F(SelectionTest, MergeRefusesDifferentGrids) {
  Run("a", 1, 0);
  SelectionOptions o = TinySelectionOptions();
  o.seeds = 1;
  SelectionRunOptions run;
  run.progress = false;
  run.max_cells = 0;
  RunSelection(MakeSelectionPlan(problems_, o), problems_, run, dir_ / "b");
  try {
    MergeSelection({dir_ / "a", dir_ / "b"}, dir_ / "out");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("different grid"));
  }
  EXPECT_THROW(MergeSelection({dir_ / "nothing"}, dir_ / "out"), InputError);
}

TEST_F(SelectionTest, DivergingAndNanCellsAreMarkedNotDropped) {
  const selection_testing::FailingSelection f = selection_testing::FailingSelectionProblems();
  const SelectionPlan plan = MakeSelectionPlan(f.problems, f.options);
  SelectionRunOptions run;
  run.progress = false;
  RunSelection(plan, f.problems, run, dir_ / "wild");
  const json sel = io::ReadJsonFile(dir_ / "wild" / "selection.json");
  ASSERT_EQ(sel["method_grid"].size(), 2u);
  const json& d = sel["method_grid"][0];
  EXPECT_EQ(d["status"], "diverged") << d.dump();
  EXPECT_EQ(d["seeds_diverged"], 1);
  EXPECT_GT(d["train_mse"].get<double>(), 1.05 * d["per_seed"][0]["first_epoch_mse"].get<double>());
  const json& c = sel["method_grid"][1];
  EXPECT_EQ(c["status"], "nan") << c.dump();
  EXPECT_EQ(c["seeds_nan"], 1);
  EXPECT_TRUE(c["train_mse"].is_null());
  EXPECT_EQ(c["per_seed"][0]["epochs_run"].get<int>(), 1);  // stopped at once
  // Neither is a "best" cell; both are in the tables with their marks.
  EXPECT_TRUE(sel["best"]["method"]["wild"]["by_test_mse"].is_null());
  const std::string md = io::ReadFile(dir_ / "wild" / "selection.md");
  EXPECT_THAT(md, HasSubstr("†"));
  EXPECT_THAT(md, HasSubstr("NaN"));
  EXPECT_THAT(md, HasSubstr("nan (1 NaN, 0 diverged of 1)"));
  // No cell has status ok, so the heatmaps outline none (not the lowest
  // diverged value).
  EXPECT_THAT(io::ReadFile(dir_ / "wild" / "figures" / "method_test_mse.gp"),
              Not(HasSubstr("set object")));
}

TEST(SelectionShardTest, ParsesAndRejects) {
  int i = 0, n = 0;
  ParseShard("2/8", &i, &n);
  EXPECT_EQ(i, 2);
  EXPECT_EQ(n, 8);
  for (const char* bad : {"0/2", "3/2", "2", "a/b", "/2", "1/", "-1/2", "1/0"}) {
    EXPECT_THROW(ParseShard(bad, &i, &n), InputError) << bad;
  }
}

}  // namespace
}  // namespace annloc
