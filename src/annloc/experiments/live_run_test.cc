#include "annloc/experiments/live_run.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "annloc/common/error.h"
#include "annloc/io/world_file.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

LiveRunOptions Rotate() {
  LiveRunOptions o;
  o.path = "rotate";
  o.path_options.turns = 1;
  o.duration_s = 8.0;
  o.seed = 5;
  return o;
}

TEST(RunLive, OracleHasNoErrorAndOdometryDrifts) {
  const WorldSpec spec = io::LoadWorld("arena");
  int calls = 0;
  const LiveTrace t =
      RunLive(spec, Rotate(),
              {{"oracle",
                [&](const LiveInput& in) -> std::optional<LiveEstimate> {
                  ++calls;
                  EXPECT_EQ(in.scan.ranges.size(), 360u);
                  EXPECT_EQ(in.first, calls == 1);
                  return std::nullopt;  // replaced below
                }},
               {"heading_only", [](const LiveInput& in) -> std::optional<LiveEstimate> {
                  LiveEstimate e;
                  e.theta = in.dead_reckoning.theta + DegToRad(2.0);  // odometry + 2 deg
                  return e;
                }}});
  ASSERT_FALSE(t.records.empty());
  EXPECT_EQ(calls, static_cast<int>(t.records.size()));
  const auto errs = SummarizeLive(t);
  ASSERT_EQ(errs.size(), 3u);
  EXPECT_EQ(errs[0].name, "odometry");
  EXPECT_EQ(errs[1].estimates, 0u);
  EXPECT_EQ(errs[2].x_m.count, 0u);  // no position from a heading-only estimator
  EXPECT_EQ(errs[2].heading_deg.count, t.records.size());
  // Turning in place: the odometry heading drifts; its position error stays
  // small (the odometry model's alpha4 term turns rotation noise into a
  // little translation noise, ~2 cm here).
  EXPECT_LT(errs[0].position_m.max, 0.1);
  EXPECT_GT(errs[0].heading_deg.max, 0.0);
  const nlohmann::json j = LiveErrorsJson(t);
  EXPECT_TRUE(j["heading_only"].contains("heading_error_deg"));
  EXPECT_FALSE(j["heading_only"].contains("x_error_m"));
  EXPECT_TRUE(j["odometry"].contains("position_error_m"));
}

TEST(RunLive, NoOdometryNoiseMeansExactDeadReckoning) {
  const WorldSpec spec = io::LoadWorld("arena");
  LiveRunOptions o = Rotate();
  o.odometry_noise = false;
  const LiveTrace t = RunLive(spec, o, {});
  const auto errs = SummarizeLive(t);
  EXPECT_LT(errs[0].heading_deg.max, 1e-6);
}

TEST(RunLive, WritesCsvAndFigures) {
  const WorldSpec spec = io::LoadWorld("arena");
  const LiveTrace t = RunLive(spec, Rotate(), {{"truth_copy", [](const LiveInput& in) {
                                                  return std::optional<LiveEstimate>(LiveEstimate{
                                                      in.dead_reckoning.x, in.dead_reckoning.y,
                                                      in.dead_reckoning.theta, 0.5});
                                                }}});
  const auto dir = std::filesystem::temp_directory_path() / "annloc_live_run_test";
  std::filesystem::create_directories(dir);
  WriteLiveCsv(t, dir / "live.csv");
  EXPECT_TRUE(std::filesystem::exists(dir / "live.csv"));
  const auto figs = WriteLiveFigures(t, spec.world, dir, "live");
  EXPECT_GE(figs.size(), 4u);
  EXPECT_TRUE(std::filesystem::exists(dir / "live_map.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "live_heading.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "live_view.html"));
  std::filesystem::remove_all(dir);
}

// The live page carries the scans, and each estimator's candidates and
// particles, frame by frame.
TEST(RunLive, ViewHasScansCandidatesAndParticles) {
  const WorldSpec spec = io::LoadWorld("arena");
  const LiveTrace t = RunLive(spec, Rotate(), {{"net", [](const LiveInput& in) {
                                                  LiveEstimate e(in.dead_reckoning.x,
                                                                 in.dead_reckoning.y,
                                                                 in.dead_reckoning.theta, 0.5);
                                                  e.candidates = {{in.dead_reckoning, 0.75}};
                                                  e.particles = {in.dead_reckoning,
                                                                 in.dead_reckoning};
                                                  return std::optional<LiveEstimate>(e);
                                                }}});
  ASSERT_FALSE(t.records.empty());
  EXPECT_EQ(t.records[0].ranges.size(), 360u);
  const auto dir = std::filesystem::temp_directory_path() / "annloc_live_view_test";
  std::filesystem::remove_all(dir);
  EXPECT_EQ(WriteLiveView(t, spec.world, dir, "live"), dir / "live_view.html");
  std::ifstream in(dir / "live_view_frames.jsonl");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(nlohmann::json::parse(line)["agents"][0]["laser"]["beams"], 360);
  size_t frames = 0;
  for (; std::getline(in, line); ++frames) {
    const nlohmann::json f = nlohmann::json::parse(line);
    const size_t i = f["i"].get<size_t>();
    ASSERT_LT(i, t.records.size());
    const nlohmann::json& a = f["agents"][0];
    ASSERT_EQ(a["scan"].size(), 360u);
    EXPECT_NEAR(a["scan"][7].get<double>(), t.records[i].ranges[7], 0.006);
    EXPECT_NEAR(a["est"][0]["cand"][0][3].get<double>(), 0.75, 1e-9);
    EXPECT_EQ(a["est"][0]["particles"].size(), 6u);
  }
  EXPECT_EQ(frames, t.records.size());
  std::filesystem::remove_all(dir);

  LiveRunOptions o = Rotate();
  o.keep_scans = false;
  EXPECT_TRUE(RunLive(spec, o, {}).records[0].ranges.empty());
}

TEST(RunLive, RejectsBadOptionsAndNames) {
  const WorldSpec spec = io::LoadWorld("arena");
  LiveRunOptions o = Rotate();
  o.path = "zigzag";
  EXPECT_THROW(RunLive(spec, o, {}), InputError);
  auto none = [](const LiveInput&) { return std::optional<LiveEstimate>(); };
  EXPECT_THROW(RunLive(spec, Rotate(), {{"odometry", none}}), InputError);
  EXPECT_THROW(RunLive(spec, Rotate(), {{"a", none}, {"a", none}}), InputError);
  EXPECT_THROW(RunLive(spec, Rotate(), {{"a,b", none}}), InputError);
}

}  // namespace
}  // namespace annloc
