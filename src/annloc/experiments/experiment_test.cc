// Tests of the registry, RunExperiment and Reproduce with experiments that
// exist only in this test binary: a least-squares line fit (real numbers,
// a real figure and table) and one that fails.
#include "annloc/experiments/experiment.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "annloc/experiments/config.h"
#include "annloc/experiments/reproduce.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/plot.h"
#include "annloc/io/report.h"
#include "annloc/learned/metrics.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// Fits y = a x + b to noisy samples of y = slope x + intercept.
ExperimentResult RunLineFit(const ExperimentContext& ctx) {
  ConfigReader cfg = ctx.Config();
  const int n = cfg.Get("points", ctx.quick ? 20 : 200, 2, 1000000);
  const double slope = cfg.Get("slope", 2.0);
  const double intercept = cfg.Get("intercept", 1.0);
  const double noise = cfg.Get("noise", 0.1, 0.0, 10.0);
  cfg.Finish();
  ExperimentResult r;
  r.config_used = cfg.Effective();

  Rng rng(ctx.seed);
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = Uniform(rng, 0.0, 10.0);
    y[i] = slope * x[i] + intercept + Gaussian(rng, 0.0, noise);
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int i = 0; i < n; ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  const double a = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  const double b = (sy - a * sx) / n;
  std::vector<double> residuals(n), fit(n);
  for (int i = 0; i < n; ++i) {
    fit[i] = a * x[i] + b;
    residuals[i] = std::abs(y[i] - fit[i]);
  }
  r.metrics["slope"] = a;
  r.metrics["intercept"] = b;
  r.metrics["slope_error"] = std::abs(a - slope);
  r.metrics["abs_residual"] = ToJson(Summarize(residuals));
  r.metrics["undefined"] = std::nan("");

  io::Figure fig;
  fig.title = "least-squares line fit";
  fig.x_label = "x (m)";
  fig.y_label = "y (m)";
  fig.AddColumn("x", x);
  fig.AddColumn("y", y);
  fig.AddColumn("fit", fit);
  fig.series.push_back({"x", "y", "samples", io::SeriesStyle::kPoints, "", {}});
  fig.series.push_back({"x", "fit", "fit", io::SeriesStyle::kLines, "", {}});
  r.figures.push_back(
      FigureRef::From(io::WriteFigure(fig, ctx.Path("fit.png")), "Samples and the fit."));

  TableRef t;
  t.table.caption = "Fitted parameters";
  t.table.header = {"parameter", "true", "fitted"};
  t.table.rows = {{"slope", io::FormatNumber(slope), io::FormatNumber(a)},
                  {"intercept", io::FormatNumber(intercept), io::FormatNumber(b)}};
  t.csv = "params.csv";
  io::CsvWriter csv(ctx.Path("params.csv"), t.table.header);
  csv.AddRow({"slope", slope, a});
  csv.AddRow({"intercept", intercept, b});
  csv.Commit();
  r.tables.push_back(t);

  r.notes.push_back("A test-only experiment.");
  r.targets.push_back({"/slope_error", Comparison::kLessEqual, 0.1, "test"});
  r.targets.push_back({"/abs_residual/median", Comparison::kLess, 1e-9, "unreachable"});
  r.targets.push_back({"/no/such/metric", Comparison::kGreater, 0.0, "missing"});
  r.targets.push_back({"/undefined", Comparison::kGreater, 0.0, "NaN"});
  return r;
}

ExperimentResult RunFailing(const ExperimentContext& ctx) {
  ConfigReader cfg = ctx.Config();
  cfg.Finish();
  throw InputError("failing.yaml:1: this experiment always fails");
}

class ExperimentTest : public ::testing::Test {
 protected:
  void SetUp() override {
    RegisterExperiment("test_line_fit", "least-squares line fit (test only)", RunLineFit);
    RegisterExperiment("test_failing", "always fails (test only)", RunFailing);
    dir_ = fs::temp_directory_path() /
           ("annloc_experiment_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override {
    UnregisterExperiment("test_line_fit");
    UnregisterExperiment("test_failing");
    fs::remove_all(dir_);
  }
  ExperimentContext Context(const std::string& name) {
    ExperimentContext ctx;
    ctx.out_dir = dir_ / name;
    ctx.seed = 7;
    ctx.quick = true;
    return ctx;
  }
  fs::path dir_;
};

TEST_F(ExperimentTest, RegistryListsFindsAndRejectsDuplicates) {
  const auto list = ListExperiments();
  ASSERT_GE(list.size(), 2u);
  EXPECT_TRUE(FindExperiment("test_line_fit").has_value());
  EXPECT_FALSE(FindExperiment("nope").has_value());
  EXPECT_THAT(ExperimentNames(), HasSubstr("test_line_fit, test_failing"));
  EXPECT_THROW(RegisterExperiment("test_line_fit", "", RunLineFit), std::logic_error);
  EXPECT_THROW(RegisterExperiment("list", "", RunLineFit), std::logic_error);
  EXPECT_THROW(RegisterExperiment("Bad Name", "", RunLineFit), std::logic_error);
  EXPECT_NO_THROW(RegisterAllExperiments());
  EXPECT_NO_THROW(RegisterAllExperiments());  // idempotent
}

TEST_F(ExperimentTest, UnknownExperimentListsValidNames) {
  try {
    RunExperiment("rotaton", Context("x"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown experiment 'rotaton'"));
    EXPECT_THAT(e.what(), HasSubstr("test_line_fit"));
  }
}

TEST(TargetTest, Evaluate) {
  const nlohmann::json m = {{"a", {{"b", 2.0}}}, {"s", "text"}, {"n", nullptr}};
  const TargetOutcome le = EvaluateTarget({"/a/b", Comparison::kLessEqual, 2.0, ""}, m);
  EXPECT_EQ(le.value, 2.0);
  EXPECT_EQ(le.met, true);
  EXPECT_EQ(EvaluateTarget({"/a/b", Comparison::kLess, 2.0, ""}, m).met, false);
  EXPECT_EQ(EvaluateTarget({"/a/b", Comparison::kGreater, 1.0, ""}, m).met, true);
  EXPECT_EQ(EvaluateTarget({"/a/b", Comparison::kGreaterEqual, 2.5, ""}, m).met, false);
  for (const char* p : {"/a/c", "/s", "/n", "/a/b/c", "bad"}) {
    const TargetOutcome o = EvaluateTarget({p, Comparison::kLess, 1.0, ""}, m);
    EXPECT_FALSE(o.value.has_value()) << p;
    EXPECT_FALSE(o.met.has_value()) << p;
  }
}

TEST_F(ExperimentTest, RunWritesMetricsConfigAndFragment) {
  ExperimentContext ctx = Context("fit");
  ctx.config = YAML::Load("noise: 0.05\n");
  ctx.config_source = "fit.yaml";
  const ExperimentRun run = RunExperiment("test_line_fit", ctx);
  EXPECT_TRUE(run.error.empty());
  ASSERT_EQ(run.outcomes.size(), 4u);
  EXPECT_EQ(run.outcomes[0].met, true);
  EXPECT_EQ(run.outcomes[1].met, false);
  EXPECT_FALSE(run.outcomes[2].met.has_value());
  EXPECT_FALSE(run.outcomes[3].met.has_value());
  EXPECT_TRUE(run.result.figures[0].path.is_absolute());

  const nlohmann::json m = io::ReadJsonFile(ctx.out_dir / "metrics.json");
  EXPECT_EQ(m["experiment"], "test_line_fit");
  EXPECT_EQ(m["seed"], 7);
  EXPECT_EQ(m["quick"], true);
  EXPECT_NEAR(m["metrics"]["slope"].get<double>(), 2.0, 0.1);
  EXPECT_EQ(m["metrics"]["abs_residual"]["count"], 20);
  EXPECT_TRUE(m["metrics"]["undefined"].is_null());
  EXPECT_EQ(m["non_finite"], nlohmann::json::array({"/metrics/undefined"}));
  EXPECT_EQ(m["targets"][0]["met"], true);
  EXPECT_EQ(m["targets"][1]["met"], false);
  EXPECT_TRUE(m["targets"][2]["met"].is_null());
  EXPECT_EQ(m["figures"][0]["path"], "fit.png");

  // config_used.yaml: every setting with its default, and it reproduces the run.
  const YAML::Node used = YAML::LoadFile((ctx.out_dir / "config_used.yaml").string());
  EXPECT_EQ(used["points"].as<int>(), 20);
  EXPECT_EQ(used["slope"].as<double>(), 2.0);
  EXPECT_EQ(used["noise"].as<double>(), 0.05);
  ExperimentContext again = Context("again");
  again.quick = false;  // the quick default is pinned in the file
  again.config = used;
  const ExperimentRun rerun = RunExperiment("test_line_fit", again);
  EXPECT_EQ(rerun.result.metrics["slope"], run.result.metrics["slope"]);

  const std::string md = io::ReadFile(ctx.out_dir / "report.md");
  EXPECT_THAT(md, HasSubstr("## test_line_fit"));
  EXPECT_THAT(md, HasSubstr("![Figure 1. Samples and the fit.](fit.png)"));
  EXPECT_THAT(md, HasSubstr("**Table 1. Fitted parameters (data: params.csv)**"));
  EXPECT_THAT(md, HasSubstr("/slope_error"));
  EXPECT_THAT(md, HasSubstr("- A test-only experiment."));
  EXPECT_THAT(md, HasSubstr("annloc experiment test_line_fit --seed 7 --quick"));
  EXPECT_TRUE(fs::exists(ctx.out_dir / "fit.csv"));
  EXPECT_TRUE(fs::exists(ctx.out_dir / "fit.gp"));
  EXPECT_EQ(fs::exists(ctx.out_dir / "fit.png"), run.result.figures[0].rendered);
}

TEST_F(ExperimentTest, UnknownConfigKeyFailsBeforeWritingAnything) {
  ExperimentContext ctx = Context("bad");
  ctx.config = YAML::Load("points: 10\nnoize: 1\n");
  ctx.config_source = "bad.yaml";
  try {
    RunExperiment("test_line_fit", ctx);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.yaml:2: unknown key 'noize'"));
  }
  EXPECT_FALSE(fs::exists(ctx.out_dir / "metrics.json"));
  EXPECT_FALSE(fs::exists(ctx.out_dir / "config_used.yaml"));
  // Not even the (empty) output directory stays; one that existed before
  // does, with what it held.
  EXPECT_FALSE(fs::exists(ctx.out_dir));
  fs::create_directories(ctx.out_dir);
  EXPECT_THROW(RunExperiment("test_line_fit", ctx), InputError);
  EXPECT_TRUE(fs::is_directory(ctx.out_dir));
}

TEST_F(ExperimentTest, ReproduceRunsAllAndWritesTheReport) {
  ReproduceOptions opt;
  opt.out_dir = dir_ / "out";
  opt.quick = true;
  opt.seed = 3;
  opt.only = {"test_line_fit", "test_failing"};
  opt.config = YAML::Load("test_line_fit:\n  points: 30\nsome_other_experiment_x: 1\n");
  opt.config_source = "all.yaml";
  // A section for an experiment that does not exist is an error, with line.
  try {
    Reproduce(opt);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("all.yaml:3: unknown key 'some_other_experiment_x'"));
  }
  opt.config = YAML::Load("test_line_fit:\n  points: 30\n");
  const ReproduceSummary s = Reproduce(opt);
  ASSERT_EQ(s.runs.size(), 2u);
  EXPECT_EQ(s.failed, 1);
  EXPECT_EQ(s.targets_total, 4);
  EXPECT_EQ(s.targets_met, 1);
  EXPECT_THAT(s.runs[1].error, HasSubstr("always fails"));
  EXPECT_TRUE(fs::exists(opt.out_dir / "test_line_fit" / "metrics.json"));
  EXPECT_EQ(io::ReadJsonFile(opt.out_dir / "test_line_fit" /
                             "metrics.json")["metrics"]["abs_residual"]["count"],
            30);

  const std::string md = io::ReadFile(s.report_md);
  EXPECT_THAT(md, HasSubstr("## Summary"));
  EXPECT_THAT(md, HasSubstr("| test_failing  | FAILED   |"));
  EXPECT_THAT(md, HasSubstr("| total         | 1 failed |"));
  EXPECT_THAT(md, HasSubstr("## Targets"));
  EXPECT_THAT(md, HasSubstr("/slope_error"));
  EXPECT_THAT(md, HasSubstr("| yes |"));
  EXPECT_THAT(md, HasSubstr("| NO  |"));
  EXPECT_THAT(md, HasSubstr("## Seeds"));
  EXPECT_THAT(md, HasSubstr("| master seed   |     3 |"));
  EXPECT_THAT(md, HasSubstr("![Figure 1. Samples and the fit.](../test_line_fit/fit.png)"));
  EXPECT_THAT(md, HasSubstr("FAILED: failing.yaml:1: this experiment always fails"));

  const std::string html = io::ReadFile(s.report_html);
  EXPECT_THAT(html, HasSubstr("<img src=\"../test_line_fit/fit.png\""));
  EXPECT_THAT(html, HasSubstr("<td class=\"met-no\">NO</td>"));
  EXPECT_THAT(html, HasSubstr("<figcaption>Figure 1. Samples and the fit.</figcaption>"));
  EXPECT_THAT(html, Not(HasSubstr("<script")));

  // --only with an unknown name.
  opt.only = {"test_line_fit", "nope"};
  EXPECT_THROW(Reproduce(opt), InputError);
}

}  // namespace
}  // namespace annloc
