#include "annloc/experiments/crowd_experiment.h"

#include <filesystem>
#include <string>

#include "annloc/common/error.h"
#include "annloc/experiments/experiment_test_helpers.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

class CrowdExperimentTest : public ExperimentTestBase {
 protected:
  CrowdExperimentTest() : ExperimentTestBase("crowd") {}
};

// Small enough for the sanitizer build: one world, one seed, short runs, a
// tiny model.
constexpr const char* kTiny = R"(
worlds: [rooms]
people: [0, 12]
methods: [dr, mcl, ann]
seeds: 1
scans: 20
particles: 300
training: {poses: 300, quick: true}
)";

TEST_F(CrowdExperimentTest, SameSeedSameResultAndTheDriveDoesNotDependOnThePeople) {
  ExperimentContext ctx = Context(kTiny);
  const ExperimentResult a = RunCrowd(ctx);
  ctx.threads = 1;
  ctx.out_dir = dir_ / "again";
  std::filesystem::create_directories(ctx.out_dir);
  const ExperimentResult b = RunCrowd(ctx);
  EXPECT_EQ(a.metrics.dump(), b.metrics.dump());
  const nlohmann::json& w = a.metrics["worlds"]["rooms"];
  // Dead reckoning reads no scan, and the robot's drive is the same
  // whatever the crowd: the same errors with and without people.
  EXPECT_EQ(w["dr"]["tracking"]["people_0"].dump(), w["dr"]["tracking"]["people_12"].dump());
  EXPECT_FALSE(w["dr"].contains("global"));
  // MCL tracks the empty world's loop from a start 0.1 m off to well within
  // the start noise.
  EXPECT_LT(w["mcl"]["tracking"]["people_0"]["position_error_m"]["median"].get<double>(), 0.1);
  // The people change what the lasers see.
  EXPECT_NE(w["mcl"]["tracking"]["people_0"].dump(), w["mcl"]["tracking"]["people_12"].dump());
  // Two robots, each an obstacle for the other, both localized by MCL.
  EXPECT_EQ(a.metrics["two_robots"]["mcl"]["tracking"]["seeds"].get<int>(), 2);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "two_robots_view.html"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "crowd_table.csv"));
}

TEST_F(CrowdExperimentTest, BadKeysAndValuesAreInputErrors) {
  EXPECT_THROW(RunCrowd(Context("methods: [mcl, markov]\n")), InputError);
  EXPECT_THROW(RunCrowd(Context("people: [0, 900]\n")), InputError);
  EXPECT_THROW(RunCrowd(Context("crowds: 3\n")), InputError);
}

}  // namespace
}  // namespace annloc
