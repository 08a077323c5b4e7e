#include "annloc/learned/selection.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/learned/selection_test_helpers.h"

namespace annloc {
namespace {

using nlohmann::json;
using selection_testing::TinySelectionOptions;
using selection_testing::TinySelectionProblem;
using ::testing::HasSubstr;

class SelectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    problems_ = {TinySelectionProblem("alpha", 1), TinySelectionProblem("beta", 2)};
    plan_ = MakeSelectionPlan(problems_, TinySelectionOptions());
  }

  std::vector<SelectionProblem> problems_;
  SelectionPlan plan_;
};

TEST_F(SelectionTest, PlanEnumeratesBothGridsInFixedOrder) {
  // 2 problems x (2 methods + 2 x 2 functions).
  ASSERT_EQ(plan_.cells.size(), 12u);
  EXPECT_EQ(plan_.cells[0].id, "method-alpha-rprop");
  EXPECT_EQ(plan_.cells[1].id, "method-alpha-batch");
  EXPECT_EQ(plan_.cells[2].id, "method-beta-rprop");
  EXPECT_EQ(plan_.cells[4].id, "activation-alpha-SIGMOID_SYMMETRIC-LINEAR");
  EXPECT_EQ(plan_.cells[5].id, "activation-alpha-SIGMOID_SYMMETRIC-SIGMOID_SYMMETRIC");
  EXPECT_EQ(plan_.cells[11].id, "activation-beta-LINEAR-SIGMOID_SYMMETRIC");
  for (size_t i = 0; i < plan_.cells.size(); ++i) EXPECT_EQ(plan_.cells[i].index, (int)i);
  // Method cells use the fixed functions, activation cells RPROP.
  EXPECT_EQ(plan_.cells[1].hidden, nn::Activation::kSigmoidSymmetric);
  EXPECT_EQ(plan_.cells[4].algorithm, nn::Algorithm::kRprop);
  // A cell's fingerprint changes with its settings and its data.
  SelectionOptions more = TinySelectionOptions();
  more.epochs = 16;
  EXPECT_NE(MakeSelectionPlan(problems_, more).cells[0].fingerprint, plan_.cells[0].fingerprint);
  std::vector<SelectionProblem> other = problems_;
  other[0].train.outputs[0] += 0.25f;
  const SelectionPlan p2 = MakeSelectionPlan(other, TinySelectionOptions());
  EXPECT_NE(p2.cells[0].fingerprint, plan_.cells[0].fingerprint);
  EXPECT_EQ(p2.cells[2].fingerprint, plan_.cells[2].fingerprint);  // beta unchanged
  // Round trip through JSON.
  const SelectionPlan back = SelectionPlan::FromJson(plan_.ToJson(), "plan");
  EXPECT_EQ(back.ToJson().dump(), plan_.ToJson().dump());
}

TEST_F(SelectionTest, CellIsDeterministic) {
  const json a = ComputeSelectionCell(plan_, plan_.cells[5], problems_[0]);
  const json b = ComputeSelectionCell(plan_, plan_.cells[5], problems_[0]);
  EXPECT_EQ(a.dump(), b.dump());
  // Seeds differ: the two per-seed results are not identical.
  EXPECT_NE(a["per_seed"][0]["seed"], a["per_seed"][1]["seed"]);
}

TEST_F(SelectionTest, CellResultBelongsToItsCellOnly) {
  const json a = ComputeSelectionCell(plan_, plan_.cells[0], problems_[0]);
  EXPECT_TRUE(IsSelectionCellResult(a, plan_.cells[0]));
  EXPECT_FALSE(IsSelectionCellResult(a, plan_.cells[1]));  // another cell's id
  SelectionCellSpec same_id = plan_.cells[0];
  same_id.fingerprint = plan_.cells[2].fingerprint;  // other settings or data
  EXPECT_FALSE(IsSelectionCellResult(a, same_id));
  json no_status = a;
  no_status.erase("status");
  EXPECT_FALSE(IsSelectionCellResult(no_status, plan_.cells[0]));
  EXPECT_EQ(a["id"], plan_.cells[0].id);
  EXPECT_EQ(a["method"], "rprop");
  EXPECT_EQ(a["seeds"], 2);
  EXPECT_EQ(a["per_seed"].size(), 2u);
  // The data fingerprint is the plan's, and changes with one value.
  EXPECT_EQ(SelectionDataFingerprint(problems_[0].train, problems_[0].test),
            plan_.problems[0].data_fingerprint);
  SelectionProblem other = problems_[0];
  other.test.inputs[0] += 1e-3f;
  EXPECT_NE(SelectionDataFingerprint(other.train, other.test), plan_.problems[0].data_fingerprint);
}

// The median of the seeds' final MSEs, as the cell reports it: the middle
// value for an odd count.
TEST_F(SelectionTest, CellMediansAreOverTheSeeds) {
  SelectionOptions o = TinySelectionOptions();
  o.seeds = 3;
  const SelectionPlan plan = MakeSelectionPlan(problems_, o);
  const json c = ComputeSelectionCell(plan, plan.cells[0], problems_[0]);
  ASSERT_EQ(c["status"], "ok") << c.dump();
  std::vector<double> test;
  for (const json& s : c["per_seed"]) test.push_back(s["test_mse"].get<double>());
  std::sort(test.begin(), test.end());
  EXPECT_EQ(c["test_mse"].get<double>(), test[1]);
  EXPECT_EQ(c["seeds_ok"], 3);
}

TEST(SelectionCellTest, DivergingAndNanSeedsAreMarkedNotDropped) {
  const selection_testing::FailingSelection f = selection_testing::FailingSelectionProblems();
  const SelectionPlan plan = MakeSelectionPlan(f.problems, f.options);
  const json d = ComputeSelectionCell(plan, plan.cells[0], f.problems[0]);
  EXPECT_EQ(d["status"], "diverged") << d.dump();
  EXPECT_EQ(d["seeds_diverged"], 1);
  EXPECT_EQ(d["seeds_ok"], 0);
  EXPECT_GT(d["train_mse"].get<double>(), 1.05 * d["per_seed"][0]["first_epoch_mse"].get<double>());
  const json c = ComputeSelectionCell(plan, plan.cells[1], f.problems[1]);
  EXPECT_EQ(c["status"], "nan") << c.dump();
  EXPECT_EQ(c["seeds_nan"], 1);
  EXPECT_TRUE(c["train_mse"].is_null());
  EXPECT_TRUE(c["best_test_mse"].is_null());
  EXPECT_EQ(c["per_seed"][0]["epochs_run"].get<int>(), 1);  // stopped at once
}

TEST(SelectionNamesTest, UnknownMethodListsValidNames) {
  EXPECT_EQ(ParseSelectionMethods({}).size(), static_cast<size_t>(nn::kNumAlgorithms));
  EXPECT_EQ(ParseSelectionMethods({"RPROP", "rprop", "quickprop"}).size(), 2u);
  try {
    ParseSelectionMethods({"rprop", "levenberg"});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'levenberg'"));
    EXPECT_THAT(e.what(), HasSubstr("incremental, batch, rprop, quickprop, sarprop"));
  }
}

TEST(SelectionNamesTest, UnknownActivationListsValidNames) {
  try {
    ParseSelectionActivations({"SIGMOID", "SWISH"});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'SWISH'"));
    EXPECT_THAT(e.what(), HasSubstr("SIGMOID_SYMMETRIC"));
    EXPECT_THAT(e.what(), HasSubstr("ELLIOT"));
  }
  EXPECT_THROW(ParseSelectionActivations({"99"}), InputError);
}

TEST(SelectionNamesTest, NonTrainableFunctionsAreSkippedWithReason) {
  const ActivationChoice all = ParseSelectionActivations({});
  EXPECT_EQ(all.hidden.size(), 17u);  // 21 - thresholds - gaussian stepwise - softmax
  EXPECT_EQ(all.output, all.hidden);
  bool threshold_listed = false;
  for (const auto& s : all.skipped) {
    EXPECT_FALSE(s.reason.empty());
    if (s.activation == nn::Activation::kThreshold) {
      threshold_listed = true;
      EXPECT_THAT(s.reason, HasSubstr("derivative"));
    }
    for (auto a : all.hidden) EXPECT_NE(a, s.activation);
  }
  EXPECT_TRUE(threshold_listed);
  // By name or FANN index; SOFTMAX only as an output function.
  const ActivationChoice some = ParseSelectionActivations({"5", "linear", "SOFTMAX", "THRESHOLD"});
  EXPECT_EQ(some.hidden, (std::vector<nn::Activation>{nn::Activation::kSigmoidSymmetric,
                                                      nn::Activation::kLinear}));
  EXPECT_EQ(some.output,
            (std::vector<nn::Activation>{nn::Activation::kSigmoidSymmetric, nn::Activation::kLinear,
                                         nn::Activation::kSoftmax}));
  EXPECT_EQ(some.skipped.size(), 2u);  // THRESHOLD, SOFTMAX as hidden
}

TEST(SelectionPlanTest, RejectsBadProblems) {
  SelectionOptions o = TinySelectionOptions();
  EXPECT_THROW(MakeSelectionPlan({}, o), InputError);
  SelectionProblem p = TinySelectionProblem("Bad Name", 1);
  EXPECT_THROW(MakeSelectionPlan({p}, o), InputError);
  p.name = "ok";
  EXPECT_THROW(MakeSelectionPlan({p, p}, o), InputError);  // duplicate
  SelectionProblem q = p;
  q.test = nn::TrainData{};
  EXPECT_THROW(MakeSelectionPlan({q}, o), InputError);
  o.epochs = 0;
  EXPECT_THROW(MakeSelectionPlan({p}, o), InputError);
}

}  // namespace
}  // namespace annloc
