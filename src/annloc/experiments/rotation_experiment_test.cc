#include "annloc/experiments/rotation_experiment.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "annloc/common/error.h"
#include "gtest/gtest.h"
#include "yaml-cpp/yaml.h"

namespace annloc {
namespace {

ExperimentContext Ctx(const std::string& name) {
  ExperimentContext c;
  c.out_dir = std::filesystem::temp_directory_path() / ("annloc_rotation_test_" + name);
  std::filesystem::create_directories(c.out_dir);
  c.seed = 1;
  c.quick = true;
  return c;
}

// Pinned values of the quick run at seed 1 (`annloc experiment rotation
// --quick --seed 1`; the same with --threads 1 and 2), Release build; the
// test prints them for updating the pins. Same build and seed give these
// bit for bit; kRelTol allows for float reassociation across builds (ASan
// -O1, other -march).
constexpr double kGoldenItemsMedian = 2.012459885238421;   // deg
constexpr double kGoldenArenaMedian = 36.607690051755043;  // deg
constexpr double kRelTol = 0.05;

double At(const nlohmann::json& m, const std::string& ptr) {
  return m.at(nlohmann::json::json_pointer(ptr)).get<double>();
}

// Golden: `annloc experiment rotation --quick --seed 1` on the built-in
// worlds. The numbers are pinned to a tolerance (float rounding of the
// blocked kernels may differ across CPUs), and sanity bounds hold whatever
// the pinned values.
TEST(RotationExperiment, QuickGolden) {
  const ExperimentContext ctx = Ctx("golden");
  const ExperimentResult r = RunRotationExperiment(ctx);
  const nlohmann::json& m = r.metrics;
  EXPECT_EQ(m["primary_world"], "arena-items");
  const double items = At(m, "/worlds/arena-items/network/heading_error_deg/median");
  const double arena = At(m, "/worlds/arena/network/heading_error_deg/median");
  // Sanity: the items make the heading recognisable, the vacant arena is
  // ambiguous.
  EXPECT_LT(items, 5.0);
  EXPECT_GT(arena, 3.0 * items);
  EXPECT_LT(At(m, "/network/heading_error_deg/p95"), 30.0);
  EXPECT_GT(At(m, "/odometry/heading_error_deg/max"), 0.0);
  EXPECT_GT(At(m, "/network_bytes"), 1000.0);
  // The measured values, in full, for updating the pins.
  std::printf("rotation quick seed 1: arena-items median %.17g deg, arena median %.17g deg\n",
              items, arena);
  // Pinned values.
  if (!std::isnan(kGoldenItemsMedian)) {
    EXPECT_NEAR(items, kGoldenItemsMedian, kRelTol * kGoldenItemsMedian);
  }
  if (!std::isnan(kGoldenArenaMedian)) {
    EXPECT_NEAR(arena, kGoldenArenaMedian, kRelTol * kGoldenArenaMedian);
  }
  EXPECT_EQ(m["worlds"]["arena-items"]["training_samples"].get<int>(), 180 * 4);
  EXPECT_TRUE(std::filesystem::exists(ctx.Path("rotation_arena-items.net")));
  EXPECT_TRUE(std::filesystem::exists(ctx.Path("mse_all.csv")));
  ASSERT_EQ(r.targets.size(), 3u);
  std::filesystem::remove_all(ctx.out_dir);
}

TEST(RotationExperiment, BadConfigKeyIsNamed) {
  ExperimentContext ctx = Ctx("badkey");
  ctx.config = YAML::Load("headings: 10\nnetwork: {hiden: [4]}\n");
  ctx.config_source = "rot.yaml";
  try {
    RunRotationExperiment(ctx);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hiden"), std::string::npos) << e.what();
  }
  ctx.config = YAML::Load("encoding: polar\n");
  EXPECT_THROW(RunRotationExperiment(ctx), InputError);
  std::filesystem::remove_all(ctx.out_dir);
}

}  // namespace
}  // namespace annloc
