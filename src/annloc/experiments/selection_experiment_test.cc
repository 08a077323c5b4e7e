#include "annloc/experiments/selection_experiment.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/report.h"

namespace annloc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

class SelectionExperimentTest : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("ANNLOC_GNUPLOT", "", 1);
    dir_ = fs::temp_directory_path() /
           ("annloc_selection_exp_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    RegisterAllExperiments();
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A FANN .data file of 12 rows: 2 inputs, 1 output.
  fs::path WriteData() {
    std::string text = "12 2 1\n";
    for (int i = 0; i < 12; ++i) {
      const double a = -1 + i / 6.0, b = (i % 3) - 1.0;
      text += std::to_string(a) + " " + std::to_string(b) + "\n" +
              std::to_string(0.5 * a - 0.25 * b) + "\n";
    }
    const fs::path p = dir_ / "My Data.data";
    io::WriteFileAtomic(p, text);
    return p;
  }

  ExperimentContext Context(const std::string& sub, const std::string& yaml) {
    ExperimentContext ctx;
    ctx.out_dir = dir_ / sub;
    ctx.seed = 3;
    ctx.threads = 2;
    ctx.config = YAML::Load(yaml);
    return ctx;
  }

  fs::path dir_;
};

TEST_F(SelectionExperimentTest, FannDataProblemSplitsEveryFourthRow) {
  const SelectionProblem p = SelectionProblemFromFannData(WriteData());
  EXPECT_EQ(p.name, "my-data");
  EXPECT_EQ(p.train.size(), 9u);
  EXPECT_EQ(p.test.size(), 3u);
  EXPECT_FLOAT_EQ(p.test.input(0)[0], static_cast<float>(-1 + 3 / 6.0));
}

TEST_F(SelectionExperimentTest, RunsOnUserDataThroughTheRegistry) {
  const fs::path data = WriteData();
  const std::string yaml = "{data: ['" + data.string() +
                           "'], methods: 'rprop, quickprop', activations: [LINEAR, 5, "
                           "THRESHOLD], epochs: 10, seeds: 2, hidden: 3}";
  const ExperimentRun run = RunExperiment("selection", Context("out", yaml));
  const json& m = run.result.metrics;
  EXPECT_TRUE(m["complete"].get<bool>());
  EXPECT_EQ(m["cells_total"], 2 + 4);
  EXPECT_EQ(m["cells_computed"], 6);
  EXPECT_TRUE(m["best"]["method"].contains("my-data"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "selection.json"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "metrics.json"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "report.md"));
  const std::string report = io::ReadFile(dir_ / "out" / "report.md");
  EXPECT_THAT(report, HasSubstr("training method for my-data"));
  EXPECT_THAT(report, HasSubstr("Skipped THRESHOLD"));
  // The same config again resumes: nothing to train.
  const ExperimentRun again = RunExperiment("selection", Context("out", yaml));
  EXPECT_EQ(again.result.metrics["cells_computed"], 0);
  EXPECT_EQ(again.result.metrics["cells_skipped_existing"], 6);
}

TEST_F(SelectionExperimentTest, ShardsAndMergeThroughConfig) {
  const fs::path data = WriteData();
  const std::string base = "data: ['" + data.string() +
                           "'], methods: [rprop, batch, sarprop], activations: [LINEAR], "
                           "epochs: 5, seeds: 1, hidden: 2";
  RunExperiment("selection", Context("full", "{" + base + "}"));
  const ExperimentRun s1 = RunExperiment("selection", Context("s1", "{" + base + ", shard: 1/2}"));
  RunExperiment("selection", Context("s2", "{" + base + ", shard: 2/2}"));
  EXPECT_FALSE(s1.result.metrics["complete"].get<bool>());
  const std::string merge =
      "{merge: ['" + (dir_ / "s1").string() + "', '" + (dir_ / "s2").string() + "']}";
  const ExperimentRun m = RunExperiment("selection", Context("merged", merge));
  EXPECT_TRUE(m.result.metrics["complete"].get<bool>());
  EXPECT_EQ(io::ReadFile(dir_ / "merged" / "selection.json"),
            io::ReadFile(dir_ / "full" / "selection.json"));
}

TEST_F(SelectionExperimentTest, BadNamesAreClearErrors) {
  try {
    RunExperiment("selection", Context("x", "{methods: 'rprop,foo', problems: [line]}"));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'foo'"));
    EXPECT_THAT(e.what(), HasSubstr("quickprop"));
  }
  try {
    RunExperiment("selection", Context("x", "{problems: [rotation, line]}"));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'rotation'"));
    EXPECT_THAT(e.what(), HasSubstr("rotation-vacant, rotation-items, line"));
  }
  EXPECT_THROW(RunExperiment("selection", Context("x", "{shard: 3/2}")), InputError);
  EXPECT_THROW(RunExperiment("selection", Context("x", "{epochs: 0}")), InputError);
  EXPECT_THROW(RunExperiment("selection", Context("x", "{no_such_key: 1}")), InputError);
}

TEST_F(SelectionExperimentTest, BuiltInProblemsHaveTheDocumentedShapes) {
  SelectionProblemSizes sizes;
  sizes.beams = 12;
  sizes.rotation_headings = 8;
  sizes.line_points = 8;
  sizes.line_headings = 2;
  const auto problems = BuildSelectionProblems({"line", "rotation-items"}, sizes, 5);
  ASSERT_EQ(problems.size(), 2u);
  const SelectionProblem& line = problems[0];
  EXPECT_EQ(line.name, "line");
  EXPECT_EQ(line.train.num_inputs, 12);
  EXPECT_EQ(line.train.num_outputs, 1);
  EXPECT_EQ(line.train.size(), 12u);  // 6 points x 2 headings
  EXPECT_EQ(line.test.size(), 4u);    // every 4th point
  const SelectionProblem& rot = problems[1];
  EXPECT_EQ(rot.train.num_outputs, 2);  // sin, cos
  EXPECT_EQ(rot.train.size(), 6u);
  EXPECT_EQ(rot.test.size(), 2u);
  for (float v : rot.train.inputs) {
    EXPECT_GE(v, -1.0f);
    EXPECT_LE(v, 1.0f);
  }
  for (size_t i = 0; i < rot.train.size(); ++i) {
    const auto t = rot.train.output(i);
    EXPECT_NEAR(t[0] * t[0] + t[1] * t[1], 1.0, 1e-5);
  }
  // Same seed, same data.
  const auto again = BuildSelectionProblems({"line"}, sizes, 5);
  EXPECT_EQ(again[0].train.inputs, line.train.inputs);
}

}  // namespace
}  // namespace annloc
