#include "annloc/experiments/real_experiment.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/experiments/experiment.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/carmen.h"
#include "annloc/source_dir.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

const std::string kTestData = std::string(ANNLOC_SOURCE_DIR) + "/src/annloc/experiments/testdata";

std::filesystem::path TempDir(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("real_" + name + "_" + std::to_string(::getpid()));
}

TEST(LaserForScanTest, ReproducesTheScansBeamAngles) {
  LaserScan scan;
  scan.angle_min = -kPi / 2;
  scan.angle_increment = DegToRad(1.0);
  scan.max_range = 81.83;
  scan.ranges.assign(180, 1.0f);
  const LaserOptions o = LaserForScan(scan, 0.02, 0.03);
  o.Validate();
  for (int i : {0, 90, 179}) {
    EXPECT_NEAR(o.BeamAngle(i) + o.mount.theta, scan.BeamAngle(i), 1e-12) << i;
  }
  EXPECT_EQ(o.beams, 180);
  EXPECT_DOUBLE_EQ(o.max_range, 81.83);
}

// The quick run on the real 60-scan CSAIL excerpt (testdata/PROVENANCE.md):
// map, networks, dead reckoning and the localizers all run on real data.
// Bounds are loose and physical: the map has walls, tracking MCL stays
// within 0.5 m (median) of the GMapping poses, and dead reckoning, which
// drifts, is worse than tracking MCL.
TEST(RealExperimentTest, QuickRunOnRealExcerpt) {
  RegisterAllExperiments();
  ExperimentContext ctx;
  ctx.out_dir = TempDir("quick");
  ctx.quick = true;
  ctx.seed = 3;
  ctx.config = YAML::Load("{datasets_dir: '" + kTestData +
                          "', dataset: mit-csail, segments: 5, network: {epochs: 20}, "
                          "global_particles: 2000}");
  const ExperimentRun run = RunExperiment("real", ctx);
  const nlohmann::json& m = run.result.metrics;
  const nlohmann::json& b = m["buildings"]["mit-csail"];
  EXPECT_EQ(b["scans"].get<int>(), 60);
  EXPECT_GT(b["map"]["occupied_cells"].get<int>(), 500);
  EXPECT_EQ(b["test_scans"].get<int>(), 12);
  EXPECT_TRUE(std::isfinite(b["ann_real"]["position_error_m"]["median"].get<double>()));
  EXPECT_TRUE(std::isfinite(b["ann_sim"]["position_error_m"]["median"].get<double>()));
  const double mcl = m["csail"]["mcl_tracking"]["position_error_m"]["median"].get<double>();
  const double dr = m["csail"]["dr_tracking"]["position_error_m"]["median"].get<double>();
  std::printf("quick excerpt: mcl tracking median %.3f m, dr median %.3f m\n", mcl, dr);
  EXPECT_LT(mcl, 0.5);
  EXPECT_LT(mcl, dr);
  EXPECT_TRUE(std::filesystem::exists(ctx.out_dir / "mit-csail_map.yaml"));
  EXPECT_TRUE(std::filesystem::exists(ctx.out_dir / "mit-csail_map.png"));
  EXPECT_TRUE(std::filesystem::exists(ctx.out_dir / "metrics.json"));
  EXPECT_EQ(run.outcomes.size(), 7u);  // the targets of real on one building
  std::filesystem::remove_all(ctx.out_dir);
}

// A building without raw odometry (here the CSAIL excerpt's corrected log
// in Intel's place) with the responsible networks and the sequence vote
// trained on it: the vote reads the corrected log's scans with their own
// stamps (it once read the stamps of the raw log, which only CSAIL has).
TEST(RealExperimentTest, SequenceVoteOnABuildingWithoutRawOdometry) {
  RegisterAllExperiments();
  const std::filesystem::path data = TempDir("intel-from-csail");
  std::filesystem::create_directories(data / "intel-lab");
  std::filesystem::copy_file(kTestData + "/mit-csail/csail-corrected.log.gz",
                             data / "intel-lab/intel-corrected.log.gz",
                             std::filesystem::copy_options::overwrite_existing);
  ExperimentContext ctx;
  ctx.out_dir = TempDir("intel-from-csail-out");
  ctx.quick = true;
  ctx.seed = 3;
  ctx.config = YAML::Load("{datasets_dir: '" + data.string() +
                          "', dataset: intel-lab, responsible_buildings: intel-lab, "
                          "segments: 5, network: {epochs: 5}, responsible: {regions: 2}, "
                          "responsible_poses: 100, responsible_ensemble: 1, "
                          "sequence_check: map}");
  const ExperimentRun run = RunExperiment("real", ctx);
  const nlohmann::json& r = run.result.metrics["buildings"]["intel-lab"]["ann_responsible"];
  EXPECT_EQ(r["sequence_position_error_m"]["count"].get<int>(), 12);
  EXPECT_TRUE(std::isfinite(r["sequence_position_error_m"]["median"].get<double>()));
  EXPECT_EQ(r["sequence_scans"].get<int>(), 60);  // sim-trained: every scan is unseen
  EXPECT_EQ(r["sequence_time_reversals"].get<int>(), 0);
  std::filesystem::remove_all(ctx.out_dir);
  std::filesystem::remove_all(data);
}

// The sequence vote without its check chooses among its networks' raw
// answers, so it is no better than their best in any segment; with the
// map's own ray casts as the check (the diagnostic bound) it runs as with
// the networks'.
TEST(RealExperimentTest, SequenceVoteWithoutAndWithTheMapCheck) {
  RegisterAllExperiments();
  for (const std::string check : {"off", "map"}) {
    ExperimentContext ctx;
    ctx.out_dir = TempDir("sequence-check-" + check);
    ctx.quick = true;
    ctx.seed = 3;
    ctx.config = YAML::Load("{datasets_dir: '" + kTestData +
                            "', dataset: mit-csail, segments: 5, network: {epochs: 5}, "
                            "global_particles: 2000, responsible: {regions: 2}, "
                            "responsible_poses: 100, responsible_ensemble: 1, sequence_check: " +
                            check + "}");
    const ExperimentRun run = RunExperiment("real", ctx);
    const nlohmann::json& b = run.result.metrics["buildings"]["mit-csail"];
    const nlohmann::json& r = b["ann_responsible"];
    EXPECT_EQ(r["sequence_check"].get<std::string>(), check);
    EXPECT_FALSE(r.contains("sequence_check_training_time_s")) << check;
    for (const nlohmann::json& s : b["segments"]) {
      const double seq = s["ann_sequence_median_m"].get<double>();
      EXPECT_TRUE(std::isfinite(seq)) << check;
      if (check == "off") {
        EXPECT_LE(s["sequence_best_answer_median_m"].get<double>(), seq);
      }
    }
  }
}

// On CSAIL the vote reads every raw scan between the paired ones
// (sequence_all_scans, the default) and is scored at the paired ones only.
// The excerpt's raw log holds the paired scans alone, so here each raw
// FLASER line is written twice and the second copy is the paired one.
TEST(RealExperimentTest, SequenceVoteReadsEveryRawScan) {
  RegisterAllExperiments();
  const std::filesystem::path data = TempDir("raw-between-data");
  std::filesystem::create_directories(data / "mit-csail");
  const std::filesystem::path src = kTestData + "/mit-csail";
  std::filesystem::copy_file(src / "csail-corrected.log.gz",
                             data / "mit-csail/csail-corrected.log.gz",
                             std::filesystem::copy_options::overwrite_existing);
  {
    std::istringstream in(io::ReadMaybeGzipped(src / "mit-csail.clf.gz"));
    std::ofstream out(data / "mit-csail/mit-csail.clf.gz");  // plain text: zlib reads it too
    for (std::string line; std::getline(in, line);) {
      out << line << "\n";
      if (line.rfind("FLASER", 0) == 0) out << line << "\n";
    }
  }
  {
    std::ifstream in(src / "csail-corrected-to-raw.txt");
    std::ofstream out(data / "mit-csail/csail-corrected-to-raw.txt");
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') {
        out << line << "\n";
        continue;
      }
      std::istringstream fields(line);
      long corrected = 0, raw = 0;
      fields >> corrected >> raw;
      std::string rest;
      std::getline(fields, rest);
      out << corrected << ' ' << 2 * raw + 1 << rest << "\n";
    }
  }
  std::vector<int> read;
  for (const bool all : {true, false}) {
    ExperimentContext ctx;
    ctx.out_dir = TempDir(std::string("raw-between-") + (all ? "all" : "paired"));
    ctx.quick = true;
    ctx.seed = 3;
    ctx.config = YAML::Load("{datasets_dir: '" + data.string() +
                            "', dataset: mit-csail, segments: 5, network: {epochs: 5}, "
                            "global_particles: 2000, responsible: {regions: 2}, "
                            "responsible_poses: 100, responsible_ensemble: 1, sequence_check: map, "
                            "sequence_all_scans: " +
                            (all ? "true" : "false") + "}");
    const ExperimentRun run = RunExperiment("real", ctx);
    const nlohmann::json& r = run.result.metrics["buildings"]["mit-csail"]["ann_responsible"];
    // Scored at the 12 paired test scans either way.
    EXPECT_EQ(r["sequence_position_error_m"]["count"].get<int>(), 12) << all;
    EXPECT_TRUE(std::isfinite(r["sequence_position_error_m"]["median"].get<double>())) << all;
    read.push_back(r["sequence_scans"].get<int>());
    // The copies share their stamps: no scan runs back in time.
    EXPECT_EQ(r["sequence_time_reversals"].get<int>(), 0) << all;
    std::filesystem::remove_all(ctx.out_dir);
  }
  // Raw scans 1 to 119 (the first paired one to the last), or the 60 paired.
  EXPECT_EQ(read, (std::vector<int>{119, 60}));
  // A raw scan between the paired ones with a reading too few is an error
  // naming it (raw scan 2: the first unpaired copy after raw scan 1).
  {
    std::istringstream in(io::ReadMaybeGzipped(data / "mit-csail/mit-csail.clf.gz"));
    std::string text;
    int flaser = 0;
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("FLASER", 0) == 0 && flaser++ == 2) {
        std::istringstream fields(line);
        std::vector<std::string> tok;
        for (std::string t; fields >> t;) tok.push_back(t);
        const int n = std::stoi(tok[1]);
        tok[1] = std::to_string(n - 1);
        tok.erase(tok.begin() + 2 + n - 1);
        line.clear();
        for (const std::string& t : tok) line += (line.empty() ? "" : " ") + t;
      }
      text += line + "\n";
    }
    std::ofstream(data / "mit-csail/mit-csail.clf.gz") << text;
  }
  ExperimentContext ctx;
  ctx.out_dir = TempDir("raw-between-short");
  ctx.quick = true;
  ctx.config = YAML::Load("{datasets_dir: '" + data.string() +
                          "', dataset: mit-csail, segments: 5, network: {epochs: 5}, "
                          "global_particles: 2000, responsible: {regions: 2}, "
                          "responsible_poses: 100, responsible_ensemble: 1, sequence_check: map}");
  try {
    RunExperiment("real", ctx);
    ADD_FAILURE() << "a raw scan of the wrong length was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()),
                HasSubstr("raw scan 2 (mit-csail.clf.gz, from 0) has 360 ranges"));
  }
  std::filesystem::remove_all(ctx.out_dir);
  std::filesystem::remove_all(data);
}

TEST(RealExperimentTest, ResponsibleNetsOnSimulatedFreeSpace) {
  RegisterAllExperiments();
  ExperimentContext ctx;
  ctx.out_dir = TempDir("responsible");
  ctx.quick = true;
  ctx.seed = 3;
  ctx.config = YAML::Load("{datasets_dir: '" + kTestData +
                          "', dataset: mit-csail, segments: 5, network: {epochs: 5}, "
                          "global_particles: 2000, sim_free_poses: 200, responsible: {regions: 2}, "
                          "responsible_poses: 100, responsible_ensemble: 2}");
  const ExperimentRun run = RunExperiment("real", ctx);
  const nlohmann::json& b = run.result.metrics["buildings"]["mit-csail"];
  // 3 repeats of the 48 training poses plus the 200 free-space poses.
  EXPECT_EQ(b["ann_sim"]["train_scans"].get<int>(), 3 * 48 + 200);
  const nlohmann::json& r = b["ann_responsible"];
  EXPECT_EQ(r["regions"].get<int>(), 2);
  EXPECT_EQ(r["trained_on"].get<std::string>(), "sim");  // the default
  EXPECT_EQ(r["features"].get<std::string>(), "wall");
  EXPECT_EQ(r["ensemble"].get<int>(), 2);
  ASSERT_EQ(r["member_position_error_median_m"].size(), 2u);
  ASSERT_EQ(r["member_region_accuracy"].size(), 2u);
  const double mean_accuracy = 0.5 * (r["member_region_accuracy"][0].get<double>() +
                                      r["member_region_accuracy"][1].get<double>());
  EXPECT_NEAR(r["region_accuracy"].get<double>(), mean_accuracy, 1e-12);
  // Only the 100 free-space poses of its own.
  EXPECT_EQ(r["train_scans"].get<int>(), 100);
  EXPECT_TRUE(std::isfinite(b["ann_responsible_minus_dr_median_m"].get<double>()));
  EXPECT_EQ(r["position_error_m"]["count"].get<int>(), 12);
  EXPECT_EQ(r["train_position_error_m"]["count"].get<int>(), 48);
  EXPECT_TRUE(std::isfinite(r["position_error_m"]["median"].get<double>()));
  // Simulated scans at the real test poses: the same count, an accuracy.
  EXPECT_EQ(r["sim_test_position_error_m"]["count"].get<int>(), 12);
  EXPECT_GE(r["sim_test_region_accuracy"].get<double>(), 0.0);
  EXPECT_LE(r["sim_test_region_accuracy"].get<double>(), 1.0);
  // Segment by segment over the whole log (sim-trained: every scan unseen).
  const nlohmann::json& segs = b["segments"];
  ASSERT_EQ(segs.size(), 5u);
  int scans = 0, beating = 0, seq_beating = 0;
  for (const nlohmann::json& s : segs) {
    scans += s["scans"].get<int>();
    const double ann = s["ann_responsible_median_m"].get<double>();
    beating += ann < s["dead_reckoning_median_m"].get<double>();
    // The ensemble's answer is one of its networks' answers.
    EXPECT_LE(s["best_answer_median_m"].get<double>(), ann);
    EXPECT_EQ(s["held_out"].get<bool>(), s["segment"].get<int>() == 2);
    // Sim-trained: the ensemble also ran on a simulated scan at every pose.
    EXPECT_TRUE(std::isfinite(s["ann_responsible_sim_scans_median_m"].get<double>()));
    // And the sequence vote over the same scans, among the answers of its
    // own ensemble (quick default: 8 regions), refined on the range-profile
    // networks' check: it may beat their best raw answer (see below for
    // the vote without the check).
    const double seq = s["ann_sequence_median_m"].get<double>();
    EXPECT_TRUE(std::isfinite(seq));
    seq_beating += seq < s["dead_reckoning_median_m"].get<double>();
  }
  EXPECT_EQ(b["ann_sequence_segments_beating_dr"].get<int>(), seq_beating);
  EXPECT_EQ(b["ann_sequence_segments_losing_to_dr"].get<int>(), 5 - seq_beating);
  EXPECT_EQ(r["sequence_position_error_m"]["count"].get<int>(), 12);
  EXPECT_EQ(r["sequence_regions"].get<int>(), 8);
  EXPECT_GT(r["sequence_training_time_s"].get<double>(), 0.0);
  EXPECT_GT(r["sequence_update_us_median"].get<double>(), 0.0);
  EXPECT_EQ(r["sequence_check"].get<std::string>(), "nets");  // the default
  EXPECT_GT(r["sequence_check_training_time_s"].get<double>(), 0.0);
  EXPECT_EQ(r["sequence_best_answer_position_error_m"]["count"].get<int>(), 12);
  EXPECT_EQ(scans, 60);
  EXPECT_EQ(b["ann_responsible_segments_beating_dr"].get<int>(), beating);
  EXPECT_EQ(b["ann_responsible_segments_losing_to_dr"].get<int>(), 5 - beating);
  EXPECT_EQ(b["held_out_segments_compared"].get<int>(), 1);
  // The held-out segment is the test set.
  EXPECT_DOUBLE_EQ(segs[2]["ann_responsible_median_m"].get<double>(),
                   r["position_error_m"]["median"].get<double>());
  EXPECT_LE(r["best_answer_position_error_m"]["median"].get<double>(),
            r["position_error_m"]["median"].get<double>());
  // The note names the segments that even the best answer loses.
  // And those lost on the real scans but won on the simulated ones.
  // And those that even the sequence vote's networks' best answer loses.
  std::string out_of_reach, seq_out_of_reach, real_gap;
  int seq_unreachable = 0;
  for (const nlohmann::json& s : segs) {
    const double dr = s["dead_reckoning_median_m"].get<double>();
    if (s["best_answer_median_m"].get<double>() >= dr) {
      out_of_reach += (out_of_reach.empty() ? "" : ", ") + std::to_string(s["segment"].get<int>());
    }
    if (s["sequence_best_answer_median_m"].get<double>() >= dr) {
      seq_out_of_reach +=
          (seq_out_of_reach.empty() ? "" : ", ") + std::to_string(s["segment"].get<int>());
      ++seq_unreachable;
    }
    if (s["ann_responsible_sim_scans_median_m"].get<double>() < dr &&
        s["ann_responsible_median_m"].get<double>() >= dr) {
      real_gap += (real_gap.empty() ? "" : ", ") + std::to_string(s["segment"].get<int>());
    }
  }
  bool noted = false;
  for (const std::string& note : run.result.notes) {
    if (note.find("segment by segment") == std::string::npos) continue;
    noted = true;
    EXPECT_THAT(note, HasSubstr("beats dead reckoning in " + std::to_string(beating) + " of 5"));
    if (!out_of_reach.empty()) {
      EXPECT_THAT(note, HasSubstr("segment(s) " + out_of_reach + " "));
    }
    if (seq_out_of_reach.empty()) {
      EXPECT_THAT(note, Not(HasSubstr("sequence vote's networks' best answer loses")));
    } else {
      EXPECT_THAT(note, HasSubstr("best answer loses to dead reckoning in segment(s) " +
                                  seq_out_of_reach + ": "));
    }
    if (real_gap.empty()) {
      EXPECT_THAT(note, Not(HasSubstr("on scans simulated")));
    } else {
      EXPECT_THAT(note, HasSubstr("segment(s) " + real_gap + " the ANN beats"));
    }
  }
  EXPECT_TRUE(noted);
  EXPECT_EQ(b["ann_sequence_segments_out_of_reach"].get<int>(), seq_unreachable);
  EXPECT_LE(seq_unreachable, 5 - seq_beating);  // a segment out of reach is lost
  // The table's CSV: a header and one row per segment.
  const std::string csv = io::ReadFile(ctx.out_dir / "csail_segments.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 6);
  EXPECT_TRUE(std::filesystem::exists(ctx.out_dir / "csail_ann_vs_dr.gp"));
  // The figure plots the sequence vote's networks' best answer when they
  // are its own (below: not when it reuses the responsible networks).
  const auto figure_header = [&] {
    const std::string fig_csv = io::ReadFile(ctx.out_dir / "csail_ann_vs_dr.csv");
    return fig_csv.substr(0, fig_csv.find('\n'));
  };
  EXPECT_THAT(figure_header(), HasSubstr("sequence_best_answer"));
  EXPECT_THAT(figure_header(), HasSubstr("best_answer"));
  EXPECT_GT(b["sim_free_area_m2"].get<double>(), 1.0);
  EXPECT_TRUE(std::isfinite(b["ann_real"]["train_position_error_m"]["median"].get<double>()));
  // The EKF and hybrid read the ensemble when it is trained on CSAIL
  // ('auto'), the global network when told to.
  EXPECT_EQ(run.result.metrics["csail"]["localizer_network"].get<std::string>(), "ensemble");
  // The hybrid's target: the "within the first 30 scans" on every
  // raw scan, a run that starts by scan 20 on the paired scans (the second
  // run below).
  const auto hybrid_threshold = [](const ExperimentRun& er) {
    for (const Target& t : er.result.targets) {
      if (t.metric == "/csail/hybrid_global/time_to_localize_scans") return t.threshold;
    }
    return -1.0;
  };
  EXPECT_EQ(hybrid_threshold(run), 30.0);
  ctx.config["localizer_network"] = "global";
  ctx.config["all_scans"] = false;
  ctx.config["sequence_regions"] = 0;
  const ExperimentRun with_global = RunExperiment("real", ctx);
  EXPECT_EQ(hybrid_threshold(with_global), 20.0);
  // sequence_regions 0: the vote chooses among the responsible networks
  // themselves (the same ones: same seed), trains none of its own.
  EXPECT_THAT(figure_header(), Not(HasSubstr("sequence_best_answer")));
  const nlohmann::json& b2 = with_global.result.metrics["buildings"]["mit-csail"];
  EXPECT_EQ(b2["ann_responsible"]["sequence_regions"].get<int>(), 2);
  EXPECT_EQ(b2["ann_responsible"]["sequence_training_time_s"].get<double>(), 0.0);
  ASSERT_EQ(b2["segments"].size(), 5u);
  for (size_t k = 0; k < 5; ++k) {
    const nlohmann::json& s2 = b2["segments"][k];
    EXPECT_DOUBLE_EQ(s2["sequence_best_answer_median_m"].get<double>(),
                     s2["best_answer_median_m"].get<double>());
    EXPECT_DOUBLE_EQ(s2["best_answer_median_m"].get<double>(),
                     segs[k]["best_answer_median_m"].get<double>());
    EXPECT_LE(s2["best_answer_median_m"].get<double>(), s2["ann_sequence_median_m"].get<double>());
  }
  const nlohmann::json& ce = with_global.result.metrics["csail"];
  EXPECT_EQ(ce["localizer_network"].get<std::string>(), "global");
  EXPECT_EQ(ce["hybrid_global"]["position_error_m"]["count"].get<int>(),
            run.result.metrics["csail"]["hybrid_global"]["position_error_m"]["count"].get<int>());
  // How much each hybrid used its network, for the hybrids only.
  for (const nlohmann::json* c : {&run.result.metrics.at("csail"), &ce}) {
    for (const char* k : {"hybrid_global", "hybrid_tracking"}) {
      const nlohmann::json& u = c->at(k).at("network_use");
      EXPECT_GT(u.at("measurements").get<long>(), 0) << k;
      EXPECT_LE(u.at("injections").get<long>(), u.at("measurements").get<long>()) << k;
      EXPECT_GE(u.at("candidates_proposed").get<long>(), u.at("injections").get<long>()) << k;
      // Settled (hybrid_settle_updates 20) or not (-1), never before 21
      // updates; the network is not asked after.
      const long settled = u.at("settled_after_updates").get<long>();
      EXPECT_TRUE(settled == -1 || settled >= 21) << k << " " << settled;
      if (settled > 0) {
        EXPECT_LT(u.at("measurements").get<long>(), settled) << k;
      }
      EXPECT_GE(u.at("wakes").get<long>(), 0) << k;
    }
    EXPECT_FALSE(c->at("mcl_global").contains("network_use"));
    // The kidnapping on the real log (records 0 .. k - 1, then from 2n / 3
    // on with no odometry across the gap), scored from record k on; the
    // asleep hybrid (wake ratio 0) never wakes.
    const nlohmann::json& kid = c->at("hybrid_kidnapped");
    const nlohmann::json& asleep = c->at("hybrid_kidnapped_asleep");
    const long k = kid.at("kidnap_record").get<long>();
    EXPECT_GT(k, 0);
    EXPECT_EQ(asleep.at("kidnap_record").get<long>(), k);
    EXPECT_GT(kid.at("kidnap_distance_m").get<double>(), 0.5);
    EXPECT_GT(kid.at("position_error_m").at("count").get<long>(), 0);
    EXPECT_EQ(asleep.at("network_use").at("wakes").get<long>(), 0);
    EXPECT_GE(kid.at("network_use").at("wakes").get<long>(), 0);
    const double low = kid.at("network_use").at("min_settled_likelihood_ratio").get<double>();
    EXPECT_GT(low, 0.0);
    EXPECT_LE(low, 1.0);
  }
  EXPECT_TRUE(std::filesystem::exists(ctx.out_dir / "csail_hybrid_kidnapped.csv"));
  // The replay pages of the raw-log runs: every tracking method on one,
  // every global one on the other.
  for (const char* page : {"csail_tracking_view", "csail_global_view"}) {
    std::ifstream in(ctx.out_dir / (std::string(page) + "_frames.jsonl"));
    std::string header;
    ASSERT_TRUE(std::getline(in, header)) << page;
    EXPECT_EQ(nlohmann::json::parse(header)["agents"][0]["methods"].size(),
              std::string(page) == "csail_global_view" ? 3u : 4u);
    EXPECT_TRUE(std::filesystem::exists(ctx.out_dir / (std::string(page) + ".html")));
  }
  ctx.config.remove("localizer_network");
  ctx.config.remove("all_scans");
  ctx.config.remove("sequence_regions");
  // Out-of-range keys (a negative region count for the sequence vote, a
  // wake ratio above 1): an error naming the key.
  for (const auto& [key, bad] : {std::pair<std::string, double>{"sequence_regions", -1.0},
                                 {"hybrid_wake_likelihood_ratio", 1.5}}) {
    ctx.config[key] = bad;
    try {
      RunExperiment("real", ctx);
      ADD_FAILURE() << key << " " << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(key));
    }
    ctx.config.remove(key);
  }
  // Fewer global particles than the filter's floor: a config error.
  ctx.config["global_particles"] = 500;
  EXPECT_THROW(RunExperiment("real", ctx), InputError);
  std::filesystem::remove_all(ctx.out_dir);
}

// Any CARMEN log by its path, named by its stem; a raw log with its pairing
// gives it the dead-reckoning comparison and the localizers, as the shipped
// MIT CSAIL has.
TEST(RealExperimentTest, DatasetByPathWithRawLogAndPairing) {
  RegisterAllExperiments();
  const std::string dir = kTestData + "/mit-csail/";
  ExperimentContext ctx;
  ctx.out_dir = TempDir("by-path");
  ctx.quick = true;
  ctx.seed = 3;
  ctx.config = YAML::Load("{dataset: '" + dir + "csail-corrected.log.gz', raw_log: '" + dir +
                          "mit-csail.clf.gz', pairing: '" + dir +
                          "csail-corrected-to-raw.txt', segments: 5, network: {epochs: 5}, "
                          "global_particles: 2000, responsible: {regions: 2}, "
                          "responsible_poses: 100, responsible_ensemble: 1, sequence_check: map}");
  const ExperimentRun run = RunExperiment("real", ctx);
  const nlohmann::json& m = run.result.metrics;
  ASSERT_TRUE(m["buildings"].contains("csail-corrected")) << m["buildings"].dump();
  const nlohmann::json& b = m["buildings"]["csail-corrected"];
  EXPECT_EQ(b["scans"].get<int>(), 60);
  EXPECT_TRUE(b["dead_reckoning"].is_object());
  EXPECT_TRUE(b.contains("ann_responsible"));  // auto: a log given by its path
  EXPECT_TRUE(
      std::isfinite(m["csail"]["mcl_tracking"]["position_error_m"]["median"].get<double>()));
  std::filesystem::remove_all(ctx.out_dir);
  // raw_log without pairing, and with two logs: errors naming the key.
  for (const std::string& bad :
       {"{dataset: '" + dir + "csail-corrected.log.gz', raw_log: '" + dir + "mit-csail.clf.gz'}",
        "{dataset: '" + dir + "csail-corrected.log.gz," + dir + "csail-corrected.log.gz'}"}) {
    ctx.config = YAML::Load(bad);
    EXPECT_THROW(RunExperiment("real", ctx), InputError) << bad;
  }
  EXPECT_FALSE(std::filesystem::exists(ctx.out_dir / "metrics.json"));
}

TEST(RealExperimentTest, UnknownBuildingIsAnError) {
  RegisterAllExperiments();
  ExperimentContext ctx;
  ctx.out_dir = TempDir("bad");
  ctx.quick = true;
  ctx.config = YAML::Load("{datasets_dir: '" + kTestData + "', dataset: freiburg}");
  try {
    RunExperiment("real", ctx);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'dataset': 'freiburg' is neither a shipped building"));
  }
  ctx.config = YAML::Load("{datasets_dir: '" + kTestData +
                          "', dataset: mit-csail, responsible_buildings: 'mit-csail,stata'}");
  try {
    RunExperiment("real", ctx);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'responsible_buildings': 'stata' is not a building of"));
  }
  // The ensemble as the localizers' network, but none trained.
  ctx.config = YAML::Load("{datasets_dir: '" + kTestData +
                          "', dataset: mit-csail, responsible_train: 'off', "
                          "localizer_network: ensemble}");
  try {
    RunExperiment("real", ctx);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'localizer_network': ensemble needs"));
  }
  EXPECT_FALSE(std::filesystem::exists(ctx.out_dir / "metrics.json"));
  std::filesystem::remove_all(ctx.out_dir);
}

}  // namespace
}  // namespace annloc
