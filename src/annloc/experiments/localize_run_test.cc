#include "annloc/experiments/localize_run.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/experiments/experiment_test_helpers.h"
#include "annloc/experiments/grid_experiment.h"
#include "annloc/io/carmen.h"
#include "annloc/sim/collection.h"
#include "annloc/sim/simulator.h"
#include "annloc/sim/test_worlds.h"

namespace annloc {
namespace {

using sim_testing::MakeArena;

// A localizer that reports the truth of record i shifted by offsets[i]
// along x (so its position error at scan i is exactly |offsets[i]|).
class OffsetLocalizer : public Localizer {
 public:
  OffsetLocalizer(const std::vector<LocalizeRecord>& recs, std::vector<double> offsets)
      : recs_(recs), offsets_(std::move(offsets)) {}
  std::string name() const override { return "offset"; }
  void Reset(const Pose2D&, const Eigen::Matrix3d&) override {}
  void ResetGlobal() override {}
  PoseEstimate Update(const OdometryPair&, const LaserScan&) override {
    PoseEstimate e;
    e.pose = *recs_[i_].truth;
    e.pose.x += offsets_[i_];
    e.valid = !std::isnan(offsets_[i_]);
    ++i_;
    return e;
  }
  size_t RuntimeBytes() const override { return 42; }

 private:
  const std::vector<LocalizeRecord>& recs_;
  std::vector<double> offsets_;
  size_t i_ = 0;
};

std::vector<LocalizeRecord> SimRecords(const WorldSpec& spec, int n) {
  const std::vector<ScanStep> steps = DriveScans(spec, "loop", 0.1 * n + 0.05, 3);
  std::vector<double> t;
  std::vector<Pose2D> odo, truth;
  std::vector<std::vector<float>> r;
  for (const ScanStep& s : steps) {
    t.push_back(s.time);
    odo.push_back(s.odometry);
    truth.push_back(s.truth);
    r.push_back(s.ranges);
  }
  return MakeRecords(t, odo, r, truth, spec.laser, "test");
}

TEST(LocalizeRunTest, ScoresKnownErrors) {
  const WorldSpec spec = MakeArena();
  const std::vector<LocalizeRecord> recs = SimRecords(spec, 20);
  ASSERT_GE(recs.size(), 20u);
  // Errors: 2 m for scans 0-5, NaN (no estimate) at 6, then 0.1 m, but
  // 1 m at scan 9 (breaks the first good streak).
  std::vector<double> off(recs.size(), 0.1);
  for (int i = 0; i < 6; ++i) off[i] = 2.0;
  off[6] = std::nan("");
  off[9] = 1.0;
  OffsetLocalizer loc(recs, off);
  const LocalizeTrace trace = RunLocalizer(loc, recs);
  ASSERT_EQ(trace.estimates.size(), recs.size());
  EXPECT_EQ(trace.runtime_bytes, 42u);
  LocalizeScoring sc;
  sc.hold_scans = 3;
  const LocalizeScore s = ScoreTrace(trace, recs, sc);
  // Good scans: 7, 8 (streak 2, broken at 9), then 10, 11, 12 -> 10.
  ASSERT_TRUE(s.time_to_localize.has_value());
  EXPECT_EQ(*s.time_to_localize, 10);
  EXPECT_TRUE(s.success);
  EXPECT_EQ(s.position.non_finite, 1u);  // the scan without an estimate
  EXPECT_NEAR(s.position.median, 0.1, 1e-9);
  EXPECT_NEAR(s.position.max, 2.0, 1e-9);
  EXPECT_NEAR(s.heading.max, 0.0, 1e-9);
  // Scored from scan 10: localized at once.
  const LocalizeScore late = ScoreTrace(trace, recs, sc, 10);
  EXPECT_EQ(*late.time_to_localize, 0);
  // Never within 5 cm.
  sc.position_m = 0.05;
  EXPECT_FALSE(ScoreTrace(trace, recs, sc).time_to_localize.has_value());
  const nlohmann::json j = ScoreJson(ScoreTrace(trace, recs, sc), trace);
  EXPECT_TRUE(j["time_to_localize_scans"].is_null());
  EXPECT_FALSE(j["success"].get<bool>());
}

TEST(LocalizeRunTest, RecordsWithoutTruthDoNotBreakTheConsecutiveRun) {
  const WorldSpec spec = MakeArena();
  const std::vector<LocalizeRecord> recs = SimRecords(spec, 20);
  ASSERT_GE(recs.size(), 20u);
  // 2 m off for scans 0-4, then 0.1 m; scans 6 and 8 lose their truth (as
  // the raw CSAIL scans between two reference poses).
  std::vector<double> off(recs.size(), 0.1);
  for (int i = 0; i < 5; ++i) off[i] = 2.0;
  OffsetLocalizer loc(recs, off);
  const LocalizeTrace trace = RunLocalizer(loc, recs);
  std::vector<LocalizeRecord> sparse = recs;
  sparse[6].truth.reset();
  sparse[8].truth.reset();
  LocalizeScoring sc;
  sc.hold_scans = 3;
  const LocalizeScore s = ScoreTrace(trace, sparse, sc);
  // Scans 5, 7, 9 are three consecutive scans with a truth, all good: the
  // run starts at record 5 (a reset at 6 and 8 would give 9).
  ASSERT_TRUE(s.time_to_localize.has_value());
  EXPECT_EQ(*s.time_to_localize, 5);
  EXPECT_EQ(s.position_error_m.size(), recs.size() - 2);
  // Counted from 'from' in records: from 3, the run still starts at 5.
  EXPECT_EQ(*ScoreTrace(trace, sparse, sc, 3).time_to_localize, 2);
  // A bad scan with a truth still breaks the run: 1 m at 7 -> 9, 10, 11.
  off[7] = 1.0;
  OffsetLocalizer loc2(recs, off);
  const LocalizeScore broken = ScoreTrace(RunLocalizer(loc2, recs), sparse, sc);
  EXPECT_EQ(*broken.time_to_localize, 9);
}

TEST(LocalizeRunTest, DeadReckoningMatchesOdometryError) {
  const WorldSpec spec = MakeArena();
  const std::vector<LocalizeRecord> recs = SimRecords(spec, 30);
  LocalizerOptions o;
  std::unique_ptr<Localizer> dr =
      MakeMethod("dr", spec.world.grid, spec.laser, o, 1, nullptr, nullptr);
  dr->Reset(*recs[0].truth, Eigen::Matrix3d::Identity() * 1e-6);
  const LocalizeTrace t = RunLocalizer(*dr, recs);
  // The odometry frame starts at the true start pose, so dead reckoning
  // equals the odometry pose.
  for (size_t i = 0; i < recs.size(); ++i) {
    EXPECT_NEAR(t.estimates[i].pose.x, recs[i].odometry_pose.x, 1e-9);
    EXPECT_NEAR(t.estimates[i].pose.y, recs[i].odometry_pose.y, 1e-9);
  }
  const LocalizeScore s = ScoreTrace(t, recs, {});
  EXPECT_NEAR(s.position_error_m.front(), 0.0, 1e-9);
}

TEST(LocalizeRunTest, BadMethodListsValidNames) {
  const WorldSpec spec = MakeArena();
  try {
    MakeMethod("amcl", spec.world.grid, spec.laser, {}, 1, nullptr, nullptr);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'amcl'"), std::string::npos) << m;
    EXPECT_NE(m.find("dr, markov, mcl, ekf, ann, hybrid"), std::string::npos) << m;
  }
  EXPECT_THROW(MakeMethod("ann", spec.world.grid, spec.laser, {}, 1, nullptr, nullptr), InputError);
}

TEST(LocalizeRunTest, LogWithWrongBeamCountIsAClearError) {
  const WorldSpec spec = MakeArena();
  const SimRun run = Drive(spec, "loop", 1.0, 2);
  const io::CarmenLog log = io::ParseCarmenLog(io::FormatCarmenLog(run), "run.log");
  // Same laser: fine, with truth from TRUEPOS.
  const std::vector<LocalizeRecord> ok = RecordsFromCarmen(log, spec.laser, "run.log");
  ASSERT_FALSE(ok.empty());
  ASSERT_TRUE(ok.back().truth.has_value());
  EXPECT_NEAR(ok.back().truth->x, run.steps.back().true_pose.x, 1e-5);
  LaserOptions other = spec.laser;
  other.beams = 181;
  try {
    RecordsFromCarmen(log, other, "run.log");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("run.log:"), std::string::npos) << m;
    EXPECT_NE(m.find("has " + std::to_string(spec.laser.beams) + " beams"), std::string::npos) << m;
    EXPECT_NE(m.find("181"), std::string::npos) << m;
  }
}

// A source that returns the truth of the current record.
class OracleSource : public PoseMeasurementSource {
 public:
  explicit OracleSource(const std::vector<LocalizeRecord>& r) : recs_(r) {}
  std::optional<PoseEstimate> Measure(const LaserScan&) override {
    PoseEstimate e;
    e.pose = *recs_[i_++].truth;
    e.covariance = Eigen::Matrix3d::Identity() * 0.01;
    e.confidence = 1.0;
    return e;
  }

 private:
  const std::vector<LocalizeRecord>& recs_;
  size_t i_ = 0;
};

// A FLASER line with n beams (1 m, and 'no_echo' at beams 0 and 1) at
// logger time t.
std::string FlaserLine(int n, double no_echo, double t) {
  std::string line = "FLASER " + std::to_string(n);
  for (int i = 0; i < n; ++i) line += i < 2 ? " " + std::to_string(no_echo) : " 1.0";
  const std::string ts = std::to_string(t);
  return line + " 0.5 0.25 0.1 0.5 0.25 0.1 " + ts + " host " + ts + "\n";
}

TEST(LocalizeRunTest, LaserFromCarmenTakesTheLogsBeamGeometry) {
  // An old 180-beam FLASER log (1 degree steps from -90 degrees, 81.83 m =
  // no echo, PROVENANCE.md): not a centred laser, so the mount turns.
  const io::CarmenLog log =
      io::ParseCarmenLog(FlaserLine(180, 81.83, 1.0) + FlaserLine(180, 81.83, 2.0), "old.log");
  LaserOptions base = LaserPreset("360");
  base.range_noise_stddev = 0.02;
  const LaserOptions laser = LaserFromCarmen(log, base, "old.log");
  EXPECT_EQ(laser.beams, 180);
  EXPECT_NEAR(laser.fov, DegToRad(179.0), 1e-9);
  EXPECT_NEAR(laser.max_range, 81.83, 1e-4);
  EXPECT_DOUBLE_EQ(laser.range_noise_stddev, 0.02);
  for (int i : {0, 90, 179}) {
    EXPECT_NEAR(laser.mount.theta + laser.BeamAngle(i), DegToRad(-90.0 + i), 1e-9) << i;
  }
  // The records' scans are in the laser's frame: the localizers accept them.
  const std::vector<LocalizeRecord> recs = RecordsFromCarmen(log, laser, "old.log");
  ASSERT_EQ(recs.size(), 2u);
  EXPECT_NO_THROW(CheckScan(recs[0].scan, laser, "test"));
  EXPECT_EQ(recs[0].scan.ranges[0], static_cast<float>(laser.max_range));
  EXPECT_EQ(recs[0].scan.ranges[5], 1.0f);
  // A laser of another geometry is an error naming the line and the field.
  LaserOptions shorter = laser;
  shorter.max_range = 8.0;
  try {
    RecordsFromCarmen(log, shorter, "old.log");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("old.log:1:"), std::string::npos) << m;
    EXPECT_NE(m.find("max range"), std::string::npos) << m;
  }
  LaserOptions turned = laser;
  turned.mount.theta += DegToRad(1.0);
  EXPECT_THROW(RecordsFromCarmen(log, turned, "old.log"), InputError);
  EXPECT_THROW(LaserFromCarmen(io::ParseCarmenLog("# empty\n", "e.log"), base, "e.log"),
               InputError);
}

TEST(LocalizeRunTest, LaserFromCarmenReproducesASimulatedLaser) {
  // annloc's own log (ROBOTLASER1) of a 360-degree laser and of a mounted,
  // turned 180-degree one: the derived laser has the world's geometry.
  WorldSpec spec = MakeArena();
  for (const bool turned : {false, true}) {
    if (turned) {
      spec.laser = LaserPreset("sick");
      spec.laser.mount = Pose2D{0.1, 0.0, DegToRad(30.0)};
    }
    const SimRun run = Drive(spec, "loop", 1.0, 2);
    const io::CarmenLog log = io::ParseCarmenLog(io::FormatCarmenLog(run), "run.log");
    const LaserOptions laser = LaserFromCarmen(log, LaserPreset("hokuyo"), "run.log");
    EXPECT_EQ(laser.beams, spec.laser.beams) << turned;
    EXPECT_NEAR(laser.fov, spec.laser.fov, 1e-6) << turned;
    EXPECT_NEAR(laser.max_range, spec.laser.max_range, 1e-6) << turned;
    EXPECT_NEAR(NormalizeAngle(laser.mount.theta + laser.angle_min() -
                               (spec.laser.mount.theta + spec.laser.angle_min())),
                0.0, 1e-6)
        << turned;
    EXPECT_NEAR(laser.angle_increment(), spec.laser.angle_increment(), 1e-8) << turned;
    EXPECT_FALSE(RecordsFromCarmen(log, laser, "run.log").empty());
  }
}

// The ensemble as the EKF's / hybrid's measurement: the vote's pose with
// the given covariance and confidence score / members; its candidates are
// EnsembleHypotheses; a scan of another laser gives nothing.
TEST(LocalizeRunTest, EnsembleSourceMeasuresTheVoteAndProposesTheCandidates) {
  const TinyEnsemble tiny = MakeTinyEnsemble(20);
  const Dataset& train = tiny.train;
  const std::vector<ResponsibleNets>& members = tiny.members;
  ResponsibleEnsembleSource source(members, 0.4, 0.1, 2, 0.0);
  LaserScan scan;
  scan.ranges = train.samples[7].ranges;
  const std::optional<PoseEstimate> z = source.Measure(scan);
  ASSERT_TRUE(z.has_value());
  const EnsembleEstimate vote = EstimateByEnsemble(members, scan.ranges);
  EXPECT_EQ(z->pose.x, vote.pose.x);
  EXPECT_EQ(z->pose.y, vote.pose.y);
  EXPECT_NEAR(z->confidence, vote.score / 2.0, 1e-12);
  EXPECT_NEAR(z->covariance(0, 0), 0.16, 1e-12);
  EXPECT_NEAR(z->covariance(2, 2), 0.01, 1e-12);
  EXPECT_EQ(z->covariance(0, 1), 0.0);
  const std::vector<PoseEstimate> h = source.Hypotheses(scan);
  const std::vector<EnsembleEstimate> expected = EnsembleHypotheses(members, scan.ranges, 2, 0.0);
  ASSERT_EQ(h.size(), expected.size());
  for (size_t k = 0; k < h.size(); ++k) {
    EXPECT_EQ(h[k].pose.y, expected[k].pose.y);
    EXPECT_NEAR(h[k].confidence, std::min(1.0, expected[k].score / 2.0), 1e-12);
  }
  scan.ranges.pop_back();
  EXPECT_FALSE(source.Measure(scan).has_value());
  EXPECT_TRUE(source.Hypotheses(scan).empty());
  EXPECT_THROW(ResponsibleEnsembleSource(members, 0.0, 0.1), InputError);
  EXPECT_THROW(ResponsibleEnsembleSource(members, 0.4, 0.1, 0), InputError);
  EXPECT_THROW(ResponsibleEnsembleSource(std::span<const ResponsibleNets>(), 0.4, 0.1), InputError);
}

TEST(LocalizeRunTest, NetworkLocalizerReportsTheSource) {
  const WorldSpec spec = MakeArena();
  const std::vector<LocalizeRecord> recs = SimRecords(spec, 15);
  OracleSource src(recs);
  std::unique_ptr<Localizer> ann =
      MakeMethod("ann", spec.world.grid, spec.laser, {}, 1, &src, nullptr, 1234);
  EXPECT_EQ(ann->name(), "ann");
  EXPECT_EQ(ann->RuntimeBytes(), 1234u);
  ann->ResetGlobal();
  const LocalizeTrace t = RunLocalizer(*ann, recs);
  LocalizeScoring sc;
  sc.hold_scans = 5;
  const LocalizeScore s = ScoreTrace(t, recs, sc);
  EXPECT_EQ(*s.time_to_localize, 0);
  EXPECT_NEAR(s.position.max, 0.0, 1e-12);
}

// The replay page's frames: one per record (a short run keeps all), each
// with the estimate the trace got, the filter's particles (sampled) and the
// source's candidates for that scan.
TEST(LocalizeRunTest, ViewRecorderWritesTheRunsFrames) {
  const WorldSpec spec = MakeArena();
  const std::vector<LocalizeRecord> recs = SimRecords(spec, 20);
  OracleSource src(recs);
  std::unique_ptr<Localizer> mcl =
      MakeMethod("mcl", spec.world.grid, spec.laser, {}, 1, nullptr, nullptr);
  mcl->Reset(*recs[0].truth, Eigen::Matrix3d::Identity() * 0.01);
  const auto dir = std::filesystem::temp_directory_path() / "annloc_localize_view_test";
  std::filesystem::remove_all(dir);
  LocalizeViewRecorder view(dir, "mcl test", spec.world, spec.laser, recs, "mcl", &src);
  const LocalizeTrace t = RunLocalizer(*mcl, recs, view.Observer());
  EXPECT_EQ(view.Finish(), dir / "view.html");
  std::ifstream in(dir / "view_frames.jsonl");
  std::string line;
  std::getline(in, line);  // header
  size_t i = 0;
  for (; std::getline(in, line); ++i) {
    const nlohmann::json f = nlohmann::json::parse(line);
    ASSERT_LT(i, recs.size());
    EXPECT_EQ(f["i"], i);
    const nlohmann::json& a = f["agents"][0];
    EXPECT_EQ(a["scan"].size(), recs[i].scan.ranges.size());
    const nlohmann::json& e = a["est"][0];
    EXPECT_NEAR(e["pose"][0].get<double>(), t.estimates[i].pose.x, 1e-3);
    EXPECT_GE(e["particles"].size(), 3u * 100u);  // min_particles (KLD) or the 200 drawn
    EXPECT_LE(e["particles"].size(), 3u * 200u);
    EXPECT_NEAR(e["cand"][0][0].get<double>(), recs[i].truth->x, 1e-3);
    EXPECT_NEAR(a["truth"][1].get<double>(), recs[i].truth->y, 1e-3);
  }
  EXPECT_EQ(i, recs.size());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace annloc
