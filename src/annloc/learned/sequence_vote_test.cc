#include "annloc/learned/sequence_vote.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/learned/learned_test_helpers.h"
#include "annloc/localization/scan_matcher.h"

namespace annloc {
namespace {

EnsembleEstimate Candidate(double x, double y, double score) {
  return EnsembleEstimate{Pose2D{x, y, 0.0}, 0, score};
}

// The recursion by hand: S(c) = s(c) + memory * max_p [S(p) - cost * excess].
TEST(SequenceVoteStepTest, MatchesTheRecursionByHand) {
  SequenceVoteOptions o;
  o.max_speed_mps = 1.0;
  o.slack_m = 0.5;
  o.jump_cost_per_m = 2.0;
  o.memory = 0.5;
  const std::vector<EnsembleEstimate> prev = {Candidate(0, 0, 1.0), Candidate(10, 0, 2.0)};
  const std::vector<double> prev_score = {-0.25, 0.0};
  const std::vector<EnsembleEstimate> now = {Candidate(1, 0, 0.6), Candidate(4, 0, 0.9)};
  // dt = 2 s: reach 2.5 m.
  const std::vector<double> s = SequenceVoteStep(prev, prev_score, now, 2.0, o);
  ASSERT_EQ(s.size(), 2u);
  // (1, 0): from (0, 0) 1 m, within reach: -0.25; from (10, 0) 9 m, 6.5 m
  // beyond: 0 - 13 = -13. Best -0.25.
  EXPECT_NEAR(s[0], 0.6 + 0.5 * -0.25, 1e-12);
  // (4, 0): from (0, 0) 4 m, 1.5 beyond: -0.25 - 3 = -3.25; from (10, 0)
  // 6 m, 3.5 beyond: -7. Best -3.25.
  EXPECT_NEAR(s[1], 0.9 + 0.5 * -3.25, 1e-12);
  // At the start the path score is the candidate's own.
  const std::vector<double> first = SequenceVoteStep({}, {}, now, 0.0, o);
  EXPECT_EQ(first, (std::vector<double>{0.6, 0.9}));
  // Memory 0: the scan's own scores.
  o.memory = 0.0;
  EXPECT_EQ(SequenceVoteStep(prev, prev_score, now, 2.0, o), (std::vector<double>{0.6, 0.9}));
  EXPECT_THROW(SequenceVoteStep(prev, std::vector<double>{0.0}, now, 1.0, o), InputError);
  EXPECT_THROW(SequenceVoteStep(prev, prev_score, now, -1.0, o), InputError);
}

// A slowly moving true track against a distractor that is better scored on
// one scan but far away: the sequence keeps the track, the per-scan choice
// jumps to the distractor.
TEST(SequenceVoteStepTest, KeepsAReachableTrackThroughAnOutlier) {
  SequenceVoteOptions o;
  o.max_speed_mps = 1.0;
  o.slack_m = 0.5;
  o.jump_cost_per_m = 0.5;
  o.memory = 0.8;
  std::vector<EnsembleEstimate> prev;
  std::vector<double> prev_score;
  int track_chosen = 0, per_scan_track = 0;
  for (int t = 0; t < 10; ++t) {
    const double x = 0.8 * t;  // 0.8 m per 1 s scan
    // At t = 5 the distractor, 20 m away, outscores the track.
    const double distractor_score = t == 5 ? 2.5 : 0.5;
    const std::vector<EnsembleEstimate> now = {Candidate(x, 0, 1.5),
                                               Candidate(x, 20, distractor_score)};
    std::vector<double> s = SequenceVoteStep(prev, prev_score, now, 1.0, o);
    const size_t best = static_cast<size_t>(std::max_element(s.begin(), s.end()) - s.begin());
    track_chosen += best == 0;
    per_scan_track += now[0].score >= now[1].score;
    prev = now;
    prev_score = s;
  }
  EXPECT_EQ(track_chosen, 10);
  EXPECT_EQ(per_scan_track, 9);
}

// With real networks: per_member = 1 and memory 0 give EstimateByEnsemble's
// answer; Reset starts afresh (the same answers again); bad options and an
// empty ensemble are errors naming the field.
TEST(SequenceVoteTest, MemoryZeroIsThePerScanVoteAndResetRestarts) {
  const TinyEnsemble tiny = MakeTinyEnsemble(10);
  const Dataset& train = tiny.train;
  const std::vector<ResponsibleNets>& members = tiny.members;
  SequenceVoteOptions o;
  o.memory = 0.0;
  o.per_member = 1;
  SequenceVote per_scan(members, o);
  o.memory = 0.8;
  o.per_member = 3;
  SequenceVote seq(members, o);
  std::vector<Pose2D> first_pass;
  for (size_t i = 0; i < train.size(); i += 7) {
    const EnsembleEstimate vote = EstimateByEnsemble(members, train.samples[i].ranges);
    const EnsembleEstimate e = per_scan.Update(train.samples[i].ranges, 1.0);
    EXPECT_EQ(e.pose.x, vote.pose.x);
    EXPECT_EQ(e.pose.y, vote.pose.y);
    EXPECT_EQ(e.member, vote.member);
    first_pass.push_back(seq.Update(train.samples[i].ranges, 1.0).pose);
  }
  seq.Reset();
  size_t k = 0;
  for (size_t i = 0; i < train.size(); i += 7, ++k) {
    const Pose2D p = seq.Update(train.samples[i].ranges, 1.0).pose;
    EXPECT_EQ(p.x, first_pass[k].x);
    EXPECT_EQ(p.y, first_pass[k].y);
  }
  EXPECT_THROW(SequenceVote(std::span<const ResponsibleNets>(), o), InputError);
  SequenceVoteOptions bad;
  bad.memory = 1.5;
  try {
    SequenceVote v(members, bad);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sequence.memory"), std::string::npos);
  }
  bad = {};
  bad.max_speed_mps = 0.0;
  EXPECT_THROW(SequenceVote(members, bad), InputError);
  bad = {};
  bad.per_member = 0;
  EXPECT_THROW(SequenceVote(members, bad), InputError);
}

// The compass search climbs a smooth check to its peak, spends no more
// checks than its budget and never ends below where it started.
TEST(RefineByCheckTest, ClimbsToThePeakWithinItsBudget) {
  const Pose2D peak{1.0, -0.5, 0.3};
  int calls = 0;
  const CandidateCheck check = [&](const Pose2D& p, std::span<const float>) {
    ++calls;
    const double d2 = (p.x - peak.x) * (p.x - peak.x) + (p.y - peak.y) * (p.y - peak.y);
    const double a = AngleDiff(p.theta, peak.theta);
    return std::exp(-d2 / 0.5 - a * a);
  };
  const std::vector<float> scan;
  SequenceVoteOptions o;
  o.refine_evaluations = 600;
  Pose2D pose{0.6, -0.2, 0.1};
  const double start = check(pose, scan);
  const double fit = RefineByCheck(check, scan, o, pose);
  EXPECT_GT(fit, start);
  EXPECT_NEAR(pose.x, peak.x, 0.02);
  EXPECT_NEAR(pose.y, peak.y, 0.02);
  EXPECT_NEAR(pose.theta, peak.theta, 0.01);
  EXPECT_DOUBLE_EQ(fit, check(pose, scan));
  // Budget: the first check and whole rounds of 6.
  for (int budget : {0, 5, 6, 13}) {
    o.refine_evaluations = budget;
    Pose2D p{0.6, -0.2, 0.1};
    calls = 0;
    RefineByCheck(check, scan, o, p);
    EXPECT_EQ(calls, 1 + budget / 6 * 6) << "budget " << budget;
    if (budget == 0) {
      EXPECT_EQ(p.x, 0.6);
    }
  }
  // At the peak already: it stays there (every move is worse).
  o.refine_evaluations = 60;
  Pose2D at = peak;
  EXPECT_DOUBLE_EQ(RefineByCheck(check, scan, o, at), 1.0);
  EXPECT_EQ(at.x, peak.x);
  EXPECT_EQ(at.theta, peak.theta);
}

// A check that knows the true pose (a stand-in for range-profile networks
// that explain the scan) overrides the networks' ranking: with it, and
// the candidates refined on it and carried on, the vote's answers are
// within centimetres; carried candidates (member -1) answer where the
// networks' own do not come near enough.
TEST(SequenceVoteTest, ACheckWithRefinementAndCarryFindsAndTracksThePose) {
  const TinyEnsemble tiny = MakeTinyEnsemble(10);
  const Dataset& train = tiny.train;
  Pose2D truth;
  const CandidateCheck check = [&](const Pose2D& p, std::span<const float>) {
    const double a = AngleDiff(p.theta, truth.theta);
    return std::exp(-Distance(p, truth) * Distance(p, truth) / (2 * 0.3 * 0.3) - a * a);
  };
  SequenceVoteOptions o;
  o.per_member = 2;
  SequenceVote plain(tiny.members, o);
  o.check_weight = 20.0;
  o.refine_evaluations = 120;
  o.carry = 4;
  SequenceVote checked(tiny.members, o, check);
  std::vector<double> plain_err, checked_err;
  int carried_answers = 0;
  for (size_t i = 0; i < train.size(); i += 3) {
    truth = train.samples[i].pose;
    plain_err.push_back(Distance(plain.Update(train.samples[i].ranges, 1.0).pose, truth));
    const EnsembleEstimate e = checked.Update(train.samples[i].ranges, 1.0);
    checked_err.push_back(Distance(e.pose, truth));
    carried_answers += e.member == -1 ? 1 : 0;
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  EXPECT_LT(median(checked_err), 0.05);
  EXPECT_GT(median(plain_err), 2 * median(checked_err));
  EXPECT_GT(carried_answers, 0);
  // The check's options are checked.
  SequenceVoteOptions bad;
  bad.check_weight = -1;
  EXPECT_THROW(SequenceVote(tiny.members, bad, check), InputError);
  bad = {};
  bad.refine_step_m = 0;
  EXPECT_THROW(SequenceVote(tiny.members, bad, check), InputError);
  bad = {};
  bad.carry = -1;
  EXPECT_THROW(SequenceVote(tiny.members, bad, check), InputError);
}

// A check whose peak is off the true pose by a fixed (0.2 m, -0.15 m,
// 0.06 rad), a stand-in for range-profile networks with their own error:
// the checked vote's answers sit near that peak, a quarter metre off. With
// scan matching against the arena's map as the vote's PoseRefiner every
// answer is refined, and the median error falls to the map's cell size.
// Fixed seeds (the ensemble's and the lattice's): deterministic.
TEST(SequenceVoteTest, RefinementOnTheMapCutsTheError) {
  const TinyEnsemble tiny = MakeTinyEnsemble(10);
  const Dataset& train = tiny.train;
  const WorldSpec spec = sim_testing::MakeArena(6.0, 4.0, /*items=*/true, /*rooms=*/false, 0.05);
  const ScanMatcher matcher(spec.world.grid, train.meta.laser);
  Pose2D peak;
  const CandidateCheck check = [&](const Pose2D& p, std::span<const float>) {
    const double a = AngleDiff(p.theta, peak.theta);
    return std::exp(-Distance(p, peak) * Distance(p, peak) / (2 * 0.3 * 0.3) - a * a);
  };
  SequenceVoteOptions o;
  o.per_member = 2;
  o.check_weight = 20.0;
  o.refine_evaluations = 120;
  o.carry = 4;
  int refiner_calls = 0;
  SequenceVote checked(tiny.members, o, check);
  SequenceVote refined(tiny.members, o, check, [&](const Pose2D& p, std::span<const float> r) {
    ++refiner_calls;
    return matcher.Refine(p, r).pose;
  });
  std::vector<double> checked_err, refined_err;
  for (size_t i = 0; i < train.size(); i += 3) {
    const Sample& s = train.samples[i];
    peak = {s.pose.x + 0.2, s.pose.y - 0.15, NormalizeAngle(s.pose.theta + 0.06)};
    checked_err.push_back(Distance(checked.Update(s.ranges, 1.0).pose, s.pose));
    refined_err.push_back(Distance(refined.Update(s.ranges, 1.0).pose, s.pose));
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  EXPECT_EQ(refiner_calls, static_cast<int>(refined_err.size()));
  EXPECT_GT(median(checked_err), 0.2);
  EXPECT_LT(median(refined_err), 0.05);
}

}  // namespace
}  // namespace annloc
