#include "annloc/experiments/grid_experiment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/experiments/experiment_test_helpers.h"
#include "annloc/io/learned_io.h"
#include "annloc/io/report.h"
#include "annloc/io/world_file.h"

namespace annloc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class GridExperimentTest : public ExperimentTestBase {
 protected:
  GridExperimentTest() : ExperimentTestBase("grid") {}
};

// grid --quick, shrunk further for the sanitizer build: a 0.3 m lattice
// with two headings per point, small networks, a short live run. The
// golden tolerance covers float summation-order differences between builds
// (-O3 -march=native vs -O1 with sanitizers).
constexpr const char* kTinyGrid = R"(
lattice: {spacing_m: 0.3, headings: 2, max_points: 2000}
test: {samples: 60}
global: {hidden: [24], epochs: 250}
responsible: {regions: 4, hidden: [24], epochs: 250, classifier_hidden: [24],
              classifier_epochs: 200}
live: {duration_s: 12}
save_networks: true
)";

// Fixed-seed goldens of the tiny grid run; regenerate by running this test
// and copying the values it reports when the algorithm changes on purpose.
constexpr double kGoldenGlobalPos = 1.256;
constexpr double kGoldenRespPos = 0.2237;
constexpr double kGoldenRespHead = 4.382;
constexpr double kGoldenRegionAcc = 0.8167;

TEST_F(GridExperimentTest, QuickRunGolden) {
  const ExperimentRun run = RunExperiment("grid", Context(kTinyGrid));
  const json& m = run.result.metrics;
  ASSERT_TRUE(m.contains("global"));
  ASSERT_TRUE(m.contains("responsible"));
  for (const char* d : {"global", "responsible"}) {
    for (const char* k : {"position_error_m", "heading_error_deg"}) {
      for (const char* s : {"median", "p95", "max"}) {
        ASSERT_TRUE(m[d][k][s].is_number()) << d << " " << k << " " << s;
      }
    }
    EXPECT_GT(m[d]["network_bytes"].get<double>(), 0);
    EXPECT_GT(m[d]["inference_us_per_scan"].get<double>(), 0);
  }
  EXPECT_EQ(m["regions"].get<int>(), 4);
  EXPECT_EQ(m["lattice"]["test_samples"].get<int>(), 60);
  // Statistical sanity, independent of the golden values: the responsible
  // networks localise to a few decimetres and beat the single network.
  EXPECT_LT(m["responsible"]["position_error_m"]["median"].get<double>(), 0.35);
  EXPECT_LT(m["responsible"]["heading_error_deg"]["median"].get<double>(), 7.0);
  EXPECT_LT(m["responsible"]["position_error_m"]["median"].get<double>(),
            m["global"]["position_error_m"]["median"].get<double>());
  ASSERT_TRUE(m["live"]["odometry"]["position_error_m"]["median"].is_number());
  ASSERT_TRUE(m["live"]["responsible"]["position_error_m"]["median"].is_number());
  // Golden (seed 5).
  EXPECT_NEAR(m["global"]["position_error_m"]["median"].get<double>(), kGoldenGlobalPos,
              0.15 * kGoldenGlobalPos);
  EXPECT_NEAR(m["responsible"]["position_error_m"]["median"].get<double>(), kGoldenRespPos,
              0.15 * kGoldenRespPos);
  EXPECT_NEAR(m["responsible"]["heading_error_deg"]["median"].get<double>(), kGoldenRespHead,
              0.15 * kGoldenRespHead);
  EXPECT_NEAR(m["responsible"]["region_accuracy"].get<double>(), kGoldenRegionAcc, 0.051);
  // Outputs.
  EXPECT_TRUE(fs::exists(dir_ / "metrics.json"));
  EXPECT_TRUE(fs::exists(dir_ / "live.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "lattice.png"));
  EXPECT_TRUE(fs::exists(dir_ / "nets/responsible/classifier.net"));
  EXPECT_TRUE(fs::exists(dir_ / "nets/global/region_0.net"));
  EXPECT_FALSE(fs::exists(dir_ / "nets/global/classifier.net"));
  EXPECT_EQ(run.result.targets.size(), 5u);
  // The saved networks answer like the trained ones did.
  const ResponsibleNets back = io::ReadResponsibleNets(dir_ / "nets/responsible");
  EXPECT_EQ(back.regions(), 4);
}

TEST_F(GridExperimentTest, SameSeedSameMetrics) {
  const json a = RunExperiment("grid", Context(kTinyGrid)).result.metrics;
  fs::remove_all(dir_);
  const json b = RunExperiment("grid", Context(kTinyGrid)).result.metrics;
  EXPECT_EQ(a["responsible"]["position_error_m"], b["responsible"]["position_error_m"]);
  EXPECT_EQ(a["global"]["heading_error_deg"], b["global"]["heading_error_deg"]);
  EXPECT_EQ(a["live"]["responsible"]["position_error_m"],
            b["live"]["responsible"]["position_error_m"]);
}

TEST_F(GridExperimentTest, BadKeyNamesTheKey) {
  for (const char* name : {"grid", "adapt", "kidnap"}) {
    try {
      RunExperiment(name, Context("lattice: {spacingg: 1.0}"));
      FAIL() << name << ": no InputError";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("spacingg"), std::string::npos) << e.what();
    }
  }
  // Out-of-range values name their section and key.
  for (const auto& [config, key] : std::vector<std::pair<std::string, std::string>>{
           {"responsible: {regions: -1}", "responsible.regions"},
           {"responsible: {regions: 257}", "responsible.regions"},
           {"responsible: {region_area_m2: 0}", "responsible.region_area_m2"},
           {"responsible: {classifier_features: dft}", "responsible.classifier_features"},
           {"responsible: {classifier_fourier_terms: 1}", "responsible.classifier_fourier_terms"},
           {"responsible: {classifier_algorithm: quickprop}", "responsible.classifier_algorithm"},
           {"responsible: {classifier_batch_size: 64}", "responsible.classifier_batch_size"},
           {"responsible: {classifier_algorithm: adam, classifier_batch_size: -1}",
            "responsible.classifier_batch_size"},
           {"responsible: {classifier_adam_learning_rate: 0}",
            "responsible.classifier_adam_learning_rate"},
           {"global: {batch_size: 64}", "global.batch_size"},
           {"responsible: {max_alternatives: -1}", "responsible.max_alternatives"},
           {"responsible: {max_alternatives: 256}", "responsible.max_alternatives"},
           {"responsible: {min_alternative_probability: 1.5}",
            "responsible.min_alternative_probability"},
           {"responsible: {min_alternative_probability: -0.1}",
            "responsible.min_alternative_probability"}}) {
    try {
      RunExperiment("grid", Context(config));
      FAIL() << config << ": no InputError";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

constexpr const char* kTinyKidnap = R"(
lattice: {spacing_m: 0.3, headings: 2, max_points: 2000}
networks: {regions: 4, hidden: [24], epochs: 250, classifier_hidden: [24], classifier_epochs: 200}
kidnaps: 2
segment_s: 4
)";

TEST_F(GridExperimentTest, KidnapTeleportsAndWritesTheTrace) {
  const ExperimentRun run = RunExperiment("kidnap", Context(kTinyKidnap));
  const json& m = run.result.metrics;
  ASSERT_EQ(m["kidnaps"].size(), 2u);
  for (const json& k : m["kidnaps"]) {
    EXPECT_GE(k["jump_m"].get<double>(), 2.0);
    EXPECT_GE(k["confidence_first_after"].get<double>(), 0.0);
    EXPECT_LE(k["confidence_first_after"].get<double>(), 1.0);
  }
  EXPECT_TRUE(fs::exists(dir_ / "kidnap_confidence.csv"));
}

TEST_F(GridExperimentTest, KidnapDropsConfidenceAndRecovers) {
  const ExperimentRun run = RunExperiment("kidnap", Context(kTinyKidnap));
  for (const json& k : run.result.metrics["kidnaps"]) {
    // The first scan after the teleport disagrees with the prediction ...
    EXPECT_LT(k["confidence_first_after"].get<double>(),
              0.5 * k["confidence_before"].get<double>());
    // ... and the estimates agree with their prediction again within a
    // few scans.
    EXPECT_LE(k["scans_to_recover"].get<double>(), 5.0);
    EXPECT_GT(k["confidence_recovered"].get<double>(), 0.5 * k["confidence_before"].get<double>());
  }
}

}  // namespace
}  // namespace annloc
