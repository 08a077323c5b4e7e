#include "annloc/experiments/compare_experiment.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/io/map_server.h"
#include "annloc/io/report.h"
#include "annloc/sim/test_worlds.h"

namespace annloc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class CompareExperimentTest : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("ANNLOC_GNUPLOT", "", 1);  // no rendering in tests
    dir_ = fs::temp_directory_path() /
           ("annloc_compare_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    RegisterAllExperiments();
  }
  void TearDown() override { fs::remove_all(dir_); }

  ExperimentContext Context(const std::string& yaml) {
    ExperimentContext ctx;
    ctx.out_dir = dir_;
    ctx.seed = 1;
    ctx.quick = true;
    ctx.threads = 2;
    ctx.config = YAML::Load(yaml);
    return ctx;
  }

  fs::path dir_;
};

// compare --quick, shrunk for the sanitizer build: one world, two seeds,
// short runs, small networks and particle sets.
constexpr const char* kTiny = R"(
worlds: [arena-items]
seeds: 2
scans: 24
particles: 300
scoring: {hold_scans: 5}
within_scans: 10
test_poses: 30
lattice: {spacing_m: 0.3, headings: 2, max_points: 2000}
networks: {regions: 4, hidden: [24], epochs: 250, classifier_hidden: [24], classifier_epochs: 200}
)";

double Num(const json& m, const std::string& ptr) {
  const json& v = m.at(json::json_pointer(ptr));
  return v.is_number() ? v.get<double>() : std::nan("");
}

// Fixed-seed goldens (seed 1); regenerate by running this test and copying
// the values it reports when the algorithm changes on purpose. The
// tolerances cover float summation-order differences between builds (the
// network's error, which depends on the training numerics, gets more).
constexpr double kGoldenMclTrackingPos = 0.0409;
constexpr double kGoldenDrTrackingPos = 0.2271;
constexpr double kGoldenAnnPos = 0.290;
constexpr double kGoldenHybridGlobalSuccess = 1.0;

TEST_F(CompareExperimentTest, QuickRunGoldenAndDeterministic) {
  const ExperimentRun run = RunExperiment("compare", Context(kTiny));
  const json& m = run.result.metrics;
  for (const std::string meth : {"dr", "markov", "mcl", "ekf", "ann", "hybrid"}) {
    for (const std::string sc : {"tracking", "global", "kidnapped"}) {
      ASSERT_TRUE(m.contains(meth) && m[meth].contains(sc)) << meth << "/" << sc;
      EXPECT_EQ(m[meth][sc]["seeds"].get<int>(), 2);
      ASSERT_TRUE(m["worlds"]["arena-items"][meth].contains(sc));
    }
  }
  // Behaviour: tracking MCL beats dead reckoning; dead reckoning never
  // localizes without a start; every method reports its CPU time.
  EXPECT_LT(Num(m, "/mcl/tracking/position_error_m/median"),
            Num(m, "/dr/tracking/position_error_m/median") + 1e-9);
  EXPECT_EQ(Num(m, "/dr/global/success_rate"), 0.0);
  EXPECT_GT(Num(m, "/mcl/tracking/update_us/median"), 0.0);
  EXPECT_GT(Num(m, "/ann/tracking/runtime_bytes/network"), 0.0);
  EXPECT_EQ(Num(m, "/mcl/tracking/runtime_bytes/network"), 0.0);
  EXPECT_GT(Num(m, "/timing/mcl_5000_update_us"), 0.0);
  EXPECT_TRUE(fs::exists(dir_ / "nets/arena-items/responsible.json"));
  EXPECT_TRUE(fs::exists(dir_ / "compare_table.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "update_cpu.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "error_global.csv"));
  // A replay page per world and scenario, every method on seed 0.
  for (const std::string sc : {"tracking", "global", "kidnapped"}) {
    EXPECT_TRUE(fs::exists(dir_ / ("arena-items_" + sc + "_view.html"))) << sc;
  }
  {
    std::ifstream in(dir_ / "arena-items_global_view_frames.jsonl");
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(json::parse(header)["agents"][0]["methods"].size(), 6u);
  }
  EXPECT_FALSE(m["worlds"]["arena-items"]["network"]["cached"].get<bool>());

  // Golden (seed 1).
  EXPECT_NEAR(Num(m, "/mcl/tracking/position_error_m/median"), kGoldenMclTrackingPos, 0.02);
  EXPECT_NEAR(Num(m, "/dr/tracking/position_error_m/median"), kGoldenDrTrackingPos, 0.02);
  EXPECT_NEAR(Num(m, "/ann/tracking/position_error_m/median"), kGoldenAnnPos, 0.15);
  // The network localizes from one scan, so the hybrid finds the robot
  // without a start where MCL with the same 300 particles does not.
  EXPECT_GT(Num(m, "/hybrid/global/success_rate"), Num(m, "/mcl/global/success_rate"));
  EXPECT_NEAR(Num(m, "/hybrid/global/success_rate"), kGoldenHybridGlobalSuccess, 0.01);

  // Same seed, same result (the second run loads the cached networks; the
  // method list is not part of the network's settings).
  const std::string fewer = std::string(kTiny) + "methods: [mcl, ekf, ann, hybrid]\n";
  const ExperimentRun again = RunExperiment("compare", Context(fewer));
  const json& a = again.result.metrics;
  EXPECT_TRUE(a["worlds"]["arena-items"]["network"]["cached"].get<bool>());
  EXPECT_FALSE(a.contains("markov"));
  for (const std::string meth : {"mcl", "ekf", "ann", "hybrid"}) {
    for (const std::string sc : {"tracking", "global", "kidnapped"}) {
      EXPECT_NEAR(Num(a, "/" + meth + "/" + sc + "/position_error_m/median"),
                  Num(m, "/" + meth + "/" + sc + "/position_error_m/median"), 1e-4)
          << meth << sc;
      // Compared as text: NaN medians are written as null and NaN != NaN.
      EXPECT_EQ(a[meth][sc]["time_to_localize_scans"].dump(),
                m[meth][sc]["time_to_localize_scans"].dump());
    }
  }
}

// The hybrid section's settling and waking keys reach the hybrid: it never
// settles by default (settle_updates 0), settles once asked to, and a
// settled hybrid wakes after the kidnapping only while
// wake_likelihood_ratio > 0.
TEST_F(CompareExperimentTest, HybridSettlingAndWakingKeysReachTheHybrid) {
  const std::string base = std::string(kTiny) + "methods: [mcl, hybrid]\n";
  const auto rate = [](const json& m, const std::string& sc, const std::string& what) {
    return Num(m, "/hybrid/" + sc + "/hybrid/" + what);
  };
  const json plain = RunExperiment("compare", Context(base)).result.metrics;
  for (const std::string sc : {"tracking", "global", "kidnapped"}) {
    EXPECT_EQ(rate(plain, sc, "settled_rate"), 0.0) << sc;
    EXPECT_EQ(rate(plain, sc, "wakes_per_run"), 0.0) << sc;
  }
  EXPECT_FALSE(plain.at("mcl").at("tracking").contains("hybrid"));

  const std::string settle = base + "hybrid: {settle_updates: 3, settle_confidence: 0.5";
  const json awake = RunExperiment("compare", Context(settle + "}\n")).result.metrics;
  EXPECT_EQ(rate(awake, "tracking", "settled_rate"), 1.0);
  EXPECT_GT(rate(awake, "kidnapped", "wakes_per_run"), 0.0);
  const json asleep =
      RunExperiment("compare", Context(settle + ", wake_likelihood_ratio: 0}\n")).result.metrics;
  EXPECT_EQ(rate(asleep, "tracking", "settled_rate"), 1.0);
  EXPECT_EQ(rate(asleep, "kidnapped", "wakes_per_run"), 0.0);
  EXPECT_EQ(rate(asleep, "kidnapped", "settled_rate"), 1.0);
}

// A bare map_server map (YAML + PGM, no world file) given by its path runs,
// and goes by its file's stem in the outputs.
TEST_F(CompareExperimentTest, RunsOnABareMapServerMap) {
  const fs::path map = dir_ / "maps" / "office.yaml";
  fs::create_directories(map.parent_path());
  io::WriteMapServer(map.string(), sim_testing::MakeArena(6.0, 4.0, true, false, 0.05).world.grid);
  std::string config = kTiny;
  config.replace(config.find("[arena-items]"), 13, "['" + map.string() + "']");
  config.replace(config.find("seeds: 2"), 8, "seeds: 1");
  const json m = RunExperiment("compare", Context(config + "methods: [dr, mcl]\n")).result.metrics;
  ASSERT_TRUE(m.contains("worlds")) << m.dump();
  EXPECT_TRUE(m["worlds"].contains("office")) << m["worlds"].dump();
  EXPECT_TRUE(fs::exists(dir_ / "nets" / "office" / "responsible.json"));
}

TEST_F(CompareExperimentTest, BadMethodAndUnknownKeyAreInputErrors) {
  try {
    RunExperiment("compare", Context("methods: [mcl, amcl]\n"));
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'amcl'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("dr, markov, mcl, ekf, ann, hybrid"), std::string::npos) << msg;
  }
  EXPECT_THROW(RunExperiment("compare", Context("particle: 10\n")), InputError);
  // The hybrid section: unknown keys and out-of-range values name the key.
  for (const auto& [config, key] : std::vector<std::pair<std::string, std::string>>{
           {"hybrid: {max_hypothesis: 4}\n", "max_hypothesis"},
           {"hybrid: {max_hypotheses: 0}\n", "hybrid.max_hypotheses"},
           {"hybrid: {disagree_mass: 2}\n", "hybrid.disagree_mass"},
           {"hybrid: {proposal_fraction: 0}\n", "hybrid.proposal_fraction"}}) {
    try {
      RunExperiment("compare", Context(config));
      FAIL() << config << ": no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace annloc
