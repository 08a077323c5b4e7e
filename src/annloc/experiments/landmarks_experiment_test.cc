#include "annloc/experiments/landmarks_experiment.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "annloc/common/error.h"
#include "annloc/experiments/experiment.h"
#include "annloc/experiments/experiment_test_helpers.h"
#include "annloc/experiments/spiral_experiment.h"
#include "annloc/io/report.h"
#include "annloc/io/world_file.h"
#include "annloc/sim/simulator.h"

namespace annloc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class LandmarksTest : public ExperimentTestBase {
 protected:
  LandmarksTest() : ExperimentTestBase("landmarks") {}
};

// A small room classifier (about 0.3 s to train).
constexpr const char* kTinyRooms =
    "per_room: 120\nheadings: 1\ntest_per_room: 30\ntest_headings: 2\n"
    "classifier: {hidden: [16], epochs: 100, unknown_threshold: 0.6}\n";

TEST_F(LandmarksTest, WorldWithoutRoomsIsAClearError) {
  for (const char* name : {"landmarks", "spiral", "pathfinding"}) {
    try {
      RunExperiment(name, Context("", "arena"));
      FAIL() << name << ": no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("rooms"), std::string::npos) << e.what();
    }
  }
}

TEST_F(LandmarksTest, UnknownKeyIsRejected) {
  EXPECT_THROW(RunExperiment("landmarks", Context("per_rom: 3\n")), InputError);
}

// Golden fixed-seed runs at a tiny size (quick mode, seed 5, 2 threads),
// pinned from the Release build; regenerate by running this test when the
// algorithm changes on purpose. The tolerances cover the ASan/UBSan build's
// rounding; closed-loop rates over a few runs move in steps of 1 / runs,
// hence the wide bands there.
TEST_F(LandmarksTest, LandmarksGolden) {
  const std::string yaml =
      std::string(kTinyRooms) + "door_samples: 40\ncompare_sigmoid: true\nlive_duration_s: 20\n";
  const ExperimentRun run = RunExperiment("landmarks", Context(yaml));
  const json m = io::ReadJsonFile(dir_ / "metrics.json");
  const json& x = run.result.metrics;
  EXPECT_TRUE(m.contains("metrics") || m.contains("accuracy_in_rooms"));
  // 7 rooms x 30 points x 2 headings, those in door zones scored apart.
  EXPECT_EQ(x["samples_in_rooms"].get<int>() + x["samples_in_doors"].get<int>(), 420 + 40);
  EXPECT_NEAR(x["accuracy_in_rooms"].get<double>(), 0.961, 0.03);
  EXPECT_NEAR(x["accuracy_in_doors"].get<double>(), 0.76, 0.15);
  EXPECT_NEAR(x["unknown_rate"].get<double>(), 0.007, 0.02);
  // Statistical sanity: well above chance (1/7) and the sigmoid variant too.
  EXPECT_GT(x["sigmoid"]["accuracy_in_rooms"].get<double>(), 0.8);
  EXPECT_GT(x["live"]["accuracy_in_rooms"].get<double>(), 0.65);  // measured 0.79 and 0.96
  // The heading-invariant shape input beats the thesis' raw ranges.
  EXPECT_GT(x["accuracy_in_rooms"].get<double>(),
            x["inputs"]["ranges"]["accuracy_in_rooms"].get<double>() + 0.1);
  EXPECT_TRUE(x["inputs"].contains("fourier"));
  EXPECT_EQ(x["live"]["collisions"].get<int>(), 0);
  EXPECT_TRUE(fs::exists(dir_ / "rooms_softmax.net"));
  EXPECT_TRUE(fs::exists(dir_ / "rooms_sigmoid.net"));
  EXPECT_TRUE(fs::exists(dir_ / "confusion.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "live_probabilities.csv"));
}

TEST_F(LandmarksTest, SpiralGolden) {
  const std::string yaml =
      std::string(kTinyRooms) + "starts: 10\nmax_time_s: 40\ncompare_features: ranges\n";
  const ExperimentRun run = RunExperiment("spiral", Context(yaml));
  const json& x = run.result.metrics;
  EXPECT_EQ(x["starts"].get<int>(), 10);
  EXPECT_EQ(x["collisions"].get<int>(), 0);
  EXPECT_EQ(x["ranges"]["collisions"].get<int>(), 0);
  EXPECT_NEAR(x["success_rate"].get<double>(), 1.0, 0.1);
  // Recognised within K = 5 scans of the start (0.1 s apart, 0.3 m/s).
  EXPECT_NEAR(x["distance_to_recognition_m"]["median"].get<double>(), 0.12, 0.05);
  // The raw-range classifier is far less sure: fewer right answers.
  EXPECT_NEAR(x["ranges"]["success_rate"].get<double>(), 0.2, 0.3);
  EXPECT_LT(x["ranges"]["success_rate"].get<double>(), x["success_rate"].get<double>());
  EXPECT_TRUE(fs::exists(dir_ / "runs.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "spiral_runs.png"));
  EXPECT_TRUE(fs::exists(dir_ / "spiral_runs_ranges.png"));
  // Same seed, same result.
  fs::remove_all(dir_);
  const ExperimentRun again = RunExperiment("spiral", Context(yaml));
  EXPECT_EQ(again.result.metrics["distance_to_recognition_m"], x["distance_to_recognition_m"]);
  EXPECT_EQ(again.result.metrics["ranges"], x["ranges"]);
}

TEST_F(LandmarksTest, PathfindingGolden) {
  const std::string yaml = std::string(kTinyRooms) +
                           "train_poses: 800\ndagger_rounds: 2\ndagger_runs: 20\n"
                           "dagger_epochs: 30\npairs: 8\nmax_time_s: 60\n"
                           "network: {hidden: [32], epochs: 60}\n";
  const ExperimentRun run = RunExperiment("pathfinding", Context(yaml));
  const json& x = run.result.metrics;
  EXPECT_EQ(x["pairs"].get<int>(), 8);
  // The map-based baselines are near perfect.
  EXPECT_EQ(x["oracle"]["collisions"].get<int>(), 0);
  EXPECT_GE(x["oracle"]["success_rate"].get<double>(), 0.99);
  EXPECT_LE(x["oracle"]["path_length_ratio"].get<double>(), 1.15);
  EXPECT_GE(x["spiral_astar"]["success_rate"].get<double>(), 0.75);
  // The network: no collision ever (the guard), pinned success and accuracy.
  EXPECT_EQ(x["collisions"].get<int>(), 0);
  EXPECT_EQ(x["spiral_astar"]["collisions"].get<int>(), 0);
  EXPECT_NEAR(x["success_rate"].get<double>(), 0.375, 0.3);
  EXPECT_NEAR(x["bearing_accuracy_test"].get<double>(), 0.74, 0.06);
  EXPECT_EQ(x["dagger_rows"].size(), 2u);
  EXPECT_GT(x["train_rows"].get<int>(), x["train_rows_map"].get<int>());
  EXPECT_TRUE(fs::exists(dir_ / "steering.net"));
  EXPECT_TRUE(fs::exists(dir_ / "pairs.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "network_runs.png"));
}

}  // namespace
}  // namespace annloc
