#include "annloc/localization/hybrid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/localization/localization_test_helpers.h"
#include "annloc/localization/mcl.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

using ::testing::HasSubstr;
using testing_util::AsymmetricWorld;
using testing_util::NoisyOracle;
using testing_util::PositionError;
using testing_util::SimulateRun;
using testing_util::TestLaser;

constexpr int kKidnapAt = 100;
const Pose2D kKidnapTo{1.6, 2.0, 0.0};

// First step index >= 'from' after which the error stays below 'tol' for
// 10 steps, or -1.
int RecoveredAt(const std::vector<double>& err, int from, double tol) {
  for (int i = from; i + 10 <= static_cast<int>(err.size()); ++i) {
    bool ok = true;
    for (int j = i; j < i + 10; ++j) ok = ok && err[j] < tol;
    if (ok) return i;
  }
  return -1;
}

// The hybrid's options in these tests: 'particles' at most, MCL seeded with
// 'seed'; 'every_scan': a filter update at every scan (update_min_d and
// update_min_a 0) instead of every 0.2 m / pi / 6 rad (MclOptions).
HybridOptions TestOptions(int particles, uint64_t seed, bool every_scan) {
  HybridOptions ho;
  ho.mcl.max_particles = particles;
  ho.mcl.seed = seed;
  if (every_scan) {
    ho.mcl.update_min_d = 0.0;
    ho.mcl.update_min_a = 0.0;
  }
  return ho;
}

// Runs 'hybrid' over 'run', telling 'source' the truth before each scan;
// the position error after each update.
template <typename Source>
std::vector<double> RunErrors(HybridLocalizer& hybrid, Source& source,
                              const std::vector<testing_util::Step>& run) {
  std::vector<double> err;
  for (const auto& s : run) {
    source.set_truth(s.truth);
    err.push_back(PositionError(hybrid.Update(s.odom, s.scan), s.truth));
  }
  return err;
}

TEST(HybridTest, RecoversFromAKidnappingWithinAFewScans) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const Pose2D start{1.0, 1.0, kPi / 2};
  const auto run = SimulateRun(grid, lo, start, 220, 41, {}, kKidnapAt, kKidnapTo);
  // The network stand-in: 15 cm / 5 degrees, and 10 % garbage.
  NoisyOracle oracle(grid, 0.15, DegToRad(5), 0.1, 42);
  const HybridOptions ho = TestOptions(1000, 43, false);
  HybridLocalizer hybrid(grid, lo, ho, &oracle);
  // Plain MCL with the same budget and AMCL's suggested recovery alphas.
  MclOptions mo = ho.mcl;
  mo.recovery_alpha_slow = 0.001;
  mo.recovery_alpha_fast = 0.1;
  MclLocalizer mcl(grid, lo, mo);
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.01, 0.01, 0.005).asDiagonal();
  hybrid.Reset(start, cov);
  mcl.Reset(start, cov);
  std::vector<double> eh, em;
  for (const auto& s : run) {
    oracle.set_truth(s.truth);
    eh.push_back(PositionError(hybrid.Update(s.odom, s.scan), s.truth));
    em.push_back(PositionError(mcl.Update(s.odom, s.scan), s.truth));
  }
  // Both track before the kidnapping.
  for (int i = 5; i < kKidnapAt; ++i) {
    ASSERT_LT(eh[i], 0.3) << i;
    ASSERT_LT(em[i], 0.3) << i;
  }
  // Right after it both are metres off.
  EXPECT_GT(eh[kKidnapAt], 1.0);
  EXPECT_GT(em[kKidnapAt], 1.0);
  // The hybrid is back within 10 steps (about 5 filter updates at
  // update_min_d = 0.2 m and 0.1 m per step) and stays there.
  const int rh = RecoveredAt(eh, kKidnapAt, 0.3);
  ASSERT_GE(rh, 0);
  EXPECT_LE(rh - kKidnapAt, 10);
  // Plain MCL, same particles: not within 10 steps, and later if at all.
  EXPECT_GT(em[kKidnapAt + 10], 1.0);
  const int rm = RecoveredAt(em, kKidnapAt, 0.3);
  EXPECT_TRUE(rm < 0 || rm > rh) << rm;
  EXPECT_GT(hybrid.hybrid_stats().injections, 0);
}

TEST(HybridTest, LocalizesGloballyInAFewUpdatesWithFewParticles) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const auto run = SimulateRun(grid, lo, {1.0, 1.0, kPi / 2}, 60, 44);
  NoisyOracle oracle(grid, 0.15, DegToRad(5), 0.0, 45);
  HybridLocalizer hybrid(grid, lo, TestOptions(500, 46, false), &oracle);
  hybrid.ResetGlobal();
  const std::vector<double> err = RunErrors(hybrid, oracle, run);
  const int r = RecoveredAt(err, 0, 0.25);
  ASSERT_GE(r, 0);
  EXPECT_LE(r, 6);
}

TEST(HybridTest, GarbageMeasurementsDoNotDisturbTracking) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const Pose2D start{1.0, 1.0, kPi / 2};
  const auto run = SimulateRun(grid, lo, start, 200, 47);
  NoisyOracle oracle(grid, 0.15, DegToRad(5), 0.3, 48);  // 30 % garbage
  HybridLocalizer hybrid(grid, lo, TestOptions(HybridOptions().mcl.max_particles, 49, false),
                         &oracle);
  hybrid.Reset(start, Eigen::Vector3d(0.01, 0.01, 0.005).asDiagonal());
  double worst = 0.0;
  for (const auto& s : run) {
    oracle.set_truth(s.truth);
    worst = std::max(worst, PositionError(hybrid.Update(s.odom, s.scan), s.truth));
  }
  EXPECT_LT(worst, 0.25);
  EXPECT_GT(oracle.garbage_count(), 10);
  EXPECT_GT(hybrid.hybrid_stats().injections, 0);  // garbage disagrees
}

// A network that is sure of the wrong place: its answer is a decoy (the
// truth rotated half a turn about the world's centre, confidence 0.9), and
// only its second candidate is the truth (confidence 0.1, 10 cm / 3 deg).
class DecoyFirstSource : public PoseMeasurementSource {
 public:
  explicit DecoyFirstSource(uint64_t seed) : rng_(seed) {}
  void set_truth(const Pose2D& p) { truth_ = p; }
  std::optional<PoseEstimate> Measure(const LaserScan&) override { return Decoy(); }
  std::vector<PoseEstimate> Hypotheses(const LaserScan&) override {
    PoseEstimate t = Decoy();
    t.pose = {truth_.x + Gaussian(rng_, 0, 0.1), truth_.y + Gaussian(rng_, 0, 0.1),
              NormalizeAngle(truth_.theta + Gaussian(rng_, 0, DegToRad(3)))};
    t.confidence = 0.1;
    return {Decoy(), t};
  }

 private:
  PoseEstimate Decoy() const {
    PoseEstimate e;
    e.valid = true;
    e.confidence = 0.9;
    e.pose = {8.0 - truth_.x, 6.0 - truth_.y, NormalizeAngle(truth_.theta + kPi)};
    e.covariance = Eigen::Vector3d(0.01, 0.01, 0.003).asDiagonal();
    return e;
  }
  Rng rng_;
  Pose2D truth_;
};

TEST(HybridTest, TheSensorUpdateChoosesBetweenTheNetworksCandidates) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const auto run = SimulateRun(grid, lo, {1.0, 1.0, kPi / 2}, 60, 50);
  auto errors = [&](int max_hypotheses, HybridStats* stats) {
    DecoyFirstSource source(51);
    HybridOptions ho = TestOptions(300, 52, false);
    ho.max_hypotheses = max_hypotheses;
    HybridLocalizer hybrid(grid, lo, ho, &source);
    hybrid.ResetGlobal();
    const std::vector<double> err = RunErrors(hybrid, source, run);
    *stats = hybrid.hybrid_stats();
    return err;
  };
  HybridStats both, first_only;
  const std::vector<double> with_alternatives = errors(2, &both);
  const std::vector<double> decoy_only = errors(1, &first_only);
  // With both candidates the decoy's particles die at every update and the
  // true candidate's survive: localized within a few updates ...
  const int r = RecoveredAt(with_alternatives, 0, 0.25);
  ASSERT_GE(r, 0);
  EXPECT_LE(r, 8);
  EXPECT_GT(both.hypotheses, both.injections);  // the alternative was proposed
  // ... whereas proposing only the network's answer does not get there
  // within those updates (300 uniform particles are too few to find it).
  EXPECT_EQ(first_only.hypotheses, first_only.injections);
  const int r1 = RecoveredAt(decoy_only, 0, 0.25);
  EXPECT_TRUE(r1 < 0 || r1 > r + 5) << r1;
}

// Counts of a global run on the asymmetric world with an exact-ish oracle,
// the filter updated at every scan.
HybridStats GlobalRunStats(int lost_hold, bool full_budget, int disagree_hold = 0) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const auto run = SimulateRun(grid, lo, {1.0, 1.0, kPi / 2}, 30, 60);
  NoisyOracle oracle(grid, 0.05, DegToRad(2), 0.0, 61);
  HybridOptions ho = TestOptions(500, 62, true);
  ho.mcl.min_particles = 50;
  ho.lost_hold_updates = lost_hold;
  ho.lost_full_budget = full_budget;
  ho.disagree_hold_updates = disagree_hold;
  HybridLocalizer hybrid(grid, lo, ho, &oracle);
  hybrid.ResetGlobal();
  for (const auto& s : run) {
    oracle.set_truth(s.truth);
    hybrid.Update(s.odom, s.scan);
  }
  return hybrid.hybrid_stats();
}

TEST(HybridTest, LostHoldKeepsProposingAndRefillsTheParticleBudget) {
  const HybridStats none = GlobalRunStats(0, true);
  const HybridStats hold = GlobalRunStats(5, true);
  const HybridStats shrunk = GlobalRunStats(5, false);
  // Lost at the first update, the filter stays lost for 5 more: at least 6
  // injections, more than without the hold.
  EXPECT_GE(hold.injections, 6);
  EXPECT_GT(hold.injections, none.injections);
  // With the full budget every lost injection replaces proposal_fraction
  // (0.3) of max_particles (500); without it, of the set KLD-sampling left.
  EXPECT_GE(hold.injected_particles, 150 * 6);
  EXPECT_LT(static_cast<double>(shrunk.injected_particles) / shrunk.injections,
            static_cast<double>(hold.injected_particles) / hold.injections);
}

// A confident network that keeps placing the robot at one consistent place
// (the truth shifted by 'offset'), away from a correct track.
class ShiftedSource : public PoseMeasurementSource {
 public:
  void set_truth(const Pose2D& p) { truth_ = p; }
  std::optional<PoseEstimate> Measure(const LaserScan&) override {
    PoseEstimate e;
    e.valid = true;
    e.confidence = 0.9;
    e.covariance = Eigen::Vector3d(0.01, 0.01, 0.003).asDiagonal();
    e.pose = {truth_.x + 2.0, truth_.y, truth_.theta};
    return e;
  }

 private:
  Pose2D truth_;
};

TEST(HybridTest, PersistentDisagreementCountsAsLostOnlyWhenAskedTo) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const Pose2D start{1.0, 1.0, kPi / 2};
  const auto run = SimulateRun(grid, lo, start, 40, 63);
  auto injected = [&](int disagree_hold) {
    ShiftedSource source;
    HybridOptions ho = TestOptions(500, 64, true);
    ho.lost_hold_updates = 0;
    ho.disagree_hold_updates = disagree_hold;
    HybridLocalizer hybrid(grid, lo, ho, &source);
    hybrid.Reset(start, Eigen::Vector3d(0.01, 0.01, 0.005).asDiagonal());
    for (const auto& s : run) {
      source.set_truth(s.truth);
      hybrid.Update(s.odom, s.scan);
    }
    return hybrid.hybrid_stats().injected_particles;
  };
  // Off (the default): a disagreement alone injects with disagree_mass,
  // proposal_fraction of the (KLD-shrunk) set. On: after 3 consistent
  // disagreements the filter counts as lost and is refilled first.
  const long off = injected(0), on = injected(3);
  EXPECT_GT(off, 0);
  EXPECT_GT(on, off);
}

// A source that counts how often it is asked.
class CountingOracle : public NoisyOracle {
 public:
  using NoisyOracle::NoisyOracle;
  std::vector<PoseEstimate> Hypotheses(const LaserScan& scan) override {
    ++asked_;
    return NoisyOracle::Hypotheses(scan);
  }
  int asked() const { return asked_; }

 private:
  int asked_ = 0;
};

// settle_updates: from a global start the network localizes the filter,
// which after settle_updates sure updates in a row stops asking it and
// tracks on as plain MCL; a reset starts over. Off (0), it is asked at
// every update.
TEST(HybridTest, SettlesAfterLocalizingAndStopsAskingTheNetwork) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const auto run = SimulateRun(grid, lo, {1.0, 1.0, kPi / 2}, 150, 70);
  for (int settle : {0, 10}) {
    CountingOracle oracle(grid, 0.1, DegToRad(3), 0.0, 71);
    HybridOptions ho = TestOptions(500, 72, true);
    ho.settle_updates = settle;
    HybridLocalizer hybrid(grid, lo, ho, &oracle);
    hybrid.ResetGlobal();
    const std::vector<double> err = RunErrors(hybrid, oracle, run);
    const int r = RecoveredAt(err, 0, 0.25);
    ASSERT_GE(r, 0) << settle;
    EXPECT_LE(r, 10) << settle;
    // Still on track at the end.
    EXPECT_LT(*std::max_element(err.end() - 20, err.end()), 0.25) << settle;
    const long settled = hybrid.hybrid_stats().settled_after_updates;
    if (settle == 0) {
      EXPECT_EQ(settled, -1);
      EXPECT_EQ(oracle.asked(), static_cast<int>(run.size()));
    } else {
      // Settled a few updates after localizing, and asked no more since.
      ASSERT_GE(settled, settle + 1);
      EXPECT_LE(settled, r + settle + 10);
      EXPECT_EQ(oracle.asked(), settled - 1);
      // Tracking, it never woke up.
      EXPECT_EQ(hybrid.hybrid_stats().wakes, 0);
      // A reset starts over: asked again, settled again.
      hybrid.Reset(run.back().truth, Eigen::Vector3d(0.01, 0.01, 0.005).asDiagonal());
      EXPECT_EQ(hybrid.hybrid_stats().settled_after_updates, -1);
      const int before = oracle.asked();
      for (const auto& s : run) {
        oracle.set_truth(s.truth);
        hybrid.Update(s.odom, s.scan);
      }
      EXPECT_GT(oracle.asked(), before);
      EXPECT_GE(hybrid.hybrid_stats().settled_after_updates, settle + 1);
    }
  }
}

// wake_likelihood_ratio: a settled hybrid no longer asks the network, so
// a kidnapping leaves it on as plain MCL, lost; waking on the likelihood
// drop, it asks again and recovers, then settles anew. It does not wake
// while it tracks.
TEST(HybridTest, WakesAfterSettlingWhenKidnapped) {
  const OccupancyGrid grid = AsymmetricWorld();
  const LaserOptions lo = TestLaser();
  const Pose2D start{1.0, 1.0, kPi / 2};
  const auto run = SimulateRun(grid, lo, start, 220, 41, {}, kKidnapAt, kKidnapTo);
  for (const double wake : {0.0, HybridOptions().wake_likelihood_ratio}) {
    NoisyOracle oracle(grid, 0.15, DegToRad(5), 0.1, 42);
    HybridOptions ho = TestOptions(1000, 43, false);
    ho.settle_updates = 10;
    ho.wake_likelihood_ratio = wake;
    HybridLocalizer hybrid(grid, lo, ho, &oracle);
    hybrid.Reset(start, Eigen::Vector3d(0.01, 0.01, 0.005).asDiagonal());
    std::vector<double> err;
    long settled_before = -1, wakes_before = -1;
    for (size_t i = 0; i < run.size(); ++i) {
      if (static_cast<int>(i) == kKidnapAt) {
        settled_before = hybrid.hybrid_stats().settled_after_updates;
        wakes_before = hybrid.hybrid_stats().wakes;
      }
      oracle.set_truth(run[i].truth);
      err.push_back(PositionError(hybrid.Update(run[i].odom, run[i].scan), run[i].truth));
    }
    // Settled while tracking, and never woke before the kidnapping.
    ASSERT_GT(settled_before, 0) << wake;
    EXPECT_EQ(wakes_before, 0) << wake;
    for (int i = 5; i < kKidnapAt; ++i) ASSERT_LT(err[i], 0.3) << wake << " " << i;
    EXPECT_GT(err[kKidnapAt], 1.0) << wake;
    const int r = RecoveredAt(err, kKidnapAt, 0.3);
    if (wake == 0.0) {
      EXPECT_EQ(hybrid.hybrid_stats().wakes, 0);
      EXPECT_TRUE(r < 0 || r - kKidnapAt > 40) << r;
    } else {
      EXPECT_GE(hybrid.hybrid_stats().wakes, 1);
      ASSERT_GE(r, 0);
      EXPECT_LE(r - kKidnapAt, 30);
      // Settled again after recovering.
      EXPECT_GT(hybrid.hybrid_stats().settled_after_updates, settled_before);
    }
  }
}

// 8 m x 6 m at 0.1 m, walled, with two pairs of boxes placed with point
// symmetry about the centre (4, 3), and one small disc that breaks the
// symmetry: from a pose and its twin rotated by pi about the centre a scan
// differs only in the few beams that meet the disc.
OccupancyGrid TwinWorld() {
  OccupancyGrid g(80, 60, 0.1);
  for (int y = 0; y < 60; ++y) {
    for (int x = 0; x < 80; ++x) {
      if (x == 0 || y == 0 || x == 79 || y == 59) g.Set({x, y}, CellState::kOccupied);
    }
  }
  // Boxes (centre x, y; size x, y), then the disc.
  const double boxes[4][4] = {
      {2.5, 4.6, 1.2, 0.4}, {5.5, 1.4, 1.2, 0.4}, {2.5, 1.8, 0.4, 0.6}, {5.5, 4.2, 0.4, 0.6}};
  std::vector<Item> items;
  for (const auto& b : boxes) {
    items.emplace_back();
    items.back().shape = Item::Shape::kRectangle;
    items.back().pose = {b[0], b[1], 0.0};
    items.back().size = {b[2], b[3]};
  }
  items.emplace_back();
  items.back().shape = Item::Shape::kCircle;
  items.back().pose = {4.0, 5.6, 0.0};
  items.back().radius = 0.4;
  return DrawItems(g, items);
}

// A network fooled by the look-alike: its first, confident answer is the
// true pose's twin (rotated by pi about the centre); from its 'truth_from'th
// answer on, its second is the truth.
class TwinFirstSource : public PoseMeasurementSource {
 public:
  explicit TwinFirstSource(int truth_from) : truth_from_(truth_from) {}
  void set_truth(const Pose2D& p) { truth_ = p; }
  std::optional<PoseEstimate> Measure(const LaserScan& scan) override {
    return Hypotheses(scan).front();
  }
  std::vector<PoseEstimate> Hypotheses(const LaserScan&) override {
    PoseEstimate twin;
    twin.valid = true;
    twin.confidence = 0.9;
    twin.covariance = Eigen::Vector3d(0.01, 0.01, 0.003).asDiagonal();
    twin.pose = {8.0 - truth_.x, 6.0 - truth_.y, NormalizeAngle(truth_.theta + kPi)};
    if (asked_++ < truth_from_) return {twin};
    PoseEstimate truth = twin;
    truth.confidence = 0.5;
    truth.pose = truth_;
    return {twin, truth};
  }

 private:
  int truth_from_;
  int asked_ = 0;
  Pose2D truth_;
};

// From a global start in the twin world, the filter settles on whichever
// twin one scan favours. Scored by single scans (track_window 0) a wrong
// choice stays: the true candidate's fresh particles never outweigh the
// refined cluster at the twin. Scored over a window of scans, the true
// track accumulates the disc's evidence and re-seeds the filter, which then
// stays on it.
TEST(HybridTest, AccumulatedLikelihoodLeavesTheWrongTwin) {
  const OccupancyGrid grid = TwinWorld();
  const LaserOptions lo = TestLaser();
  const auto run = SimulateRun(grid, lo, {1.0, 1.0, kPi / 2}, 80, 80);
  auto errors = [&](int window, HybridStats* stats) {
    TwinFirstSource source(10);
    HybridOptions ho = TestOptions(500, 81, true);
    ho.mcl.sensor.max_beams = 60;
    ho.settle_updates = 20;
    ho.track_window = window;
    HybridLocalizer hybrid(grid, lo, ho, &source);
    hybrid.ResetGlobal();
    const std::vector<double> err = RunErrors(hybrid, source, run);
    *stats = hybrid.hybrid_stats();
    return err;
  };
  HybridStats single, tracked;
  const std::vector<double> old_err = errors(0, &single);
  const std::vector<double> new_err = errors(HybridOptions().track_window, &tracked);
  // Single scans: at the twin (about 2 * 3.2 m away) at the end.
  EXPECT_GT(old_err.back(), 3.0);
  EXPECT_EQ(single.track_switches, 0);
  // Accumulated: on the truth within 15 updates, and staying there.
  const int r = RecoveredAt(new_err, 0, 0.25);
  ASSERT_GE(r, 0);
  EXPECT_LE(r, 15);
  EXPECT_LT(*std::max_element(new_err.begin() + r, new_err.end()), 0.25);
  EXPECT_GE(tracked.track_switches, 1);
}

TEST(HybridTest, NeedsASourceAndValidOptions) {
  const OccupancyGrid grid = AsymmetricWorld();
  try {
    HybridLocalizer h(grid, TestLaser(), {}, nullptr);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("source"));
  }
  NoisyOracle oracle(grid, 0.1, 0.1, 0.0, 1);
  // Each out-of-range field is an InputError naming it.
  const std::vector<std::pair<std::string, std::function<void(HybridOptions&)>>> bad = {
      {"proposal_fraction", [](HybridOptions& o) { o.proposal_fraction = 0.0; }},
      {"max_hypotheses", [](HybridOptions& o) { o.max_hypotheses = 0; }},
      {"min_hypothesis_share", [](HybridOptions& o) { o.min_hypothesis_share = 1.5; }},
      {"lost_hold_updates", [](HybridOptions& o) { o.lost_hold_updates = -1; }},
      {"disagree_hold_updates", [](HybridOptions& o) { o.disagree_hold_updates = 1001; }},
      {"settle_updates", [](HybridOptions& o) { o.settle_updates = -1; }},
      {"settle_confidence", [](HybridOptions& o) { o.settle_confidence = 1.5; }},
      {"wake_likelihood_ratio", [](HybridOptions& o) { o.wake_likelihood_ratio = -0.1; }},
      {"wake_updates", [](HybridOptions& o) { o.wake_updates = 0; }},
      {"track_window", [](HybridOptions& o) { o.track_window = 101; }},
      {"max_tracks", [](HybridOptions& o) { o.max_tracks = 0; }},
      {"track_merge_distance_m", [](HybridOptions& o) { o.track_merge_distance_m = 0.0; }},
      {"track_switch_margin", [](HybridOptions& o) { o.track_switch_margin = -1.0; }},
      {"track_refine_steps", [](HybridOptions& o) { o.track_refine_steps = 0; }},
  };
  for (const auto& [field, spoil] : bad) {
    HybridOptions ho;
    spoil(ho);
    try {
      HybridLocalizer h(grid, TestLaser(), ho, &oracle);
      ADD_FAILURE() << field << " out of range was accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(field));
    }
  }
}

}  // namespace
}  // namespace annloc
