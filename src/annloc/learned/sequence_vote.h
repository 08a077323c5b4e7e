#ifndef ANNLOC_LEARNED_SEQUENCE_VOTE_H_
#define ANNLOC_LEARNED_SEQUENCE_VOTE_H_

// The ensemble of responsible networks over a scan sequence, still with no
// odometry and no map: an online Viterbi choice among each scan's candidate
// poses (EnsembleHypotheses) that a robot of bounded speed could have
// followed. A single scan is often ambiguous (a corridor looks like
// another); a run of scans is less so, in the spirit of sequence-based
// place recognition (Milford & Wyeth, SeqSLAM, ICRA 2012).
//
// Each candidate c of scan t carries a path score
//   S_t(c) = s_t(c) + memory * max_c' [ S_{t-1}(c') - jump_cost * excess(c', c) ]
//   excess(c', c) = max(0, |c - c'| - (max_speed * dt + slack))
// where s_t(c) is its ensemble score (sum of the members' region
// probabilities, in [0, members]) and dt the time since the previous scan.
// Update() answers the candidate of best S_t: causal (it never looks
// ahead), so it runs online as a localizer would. memory = 0 is the
// scan's best-scored candidate (with per_member = 1 EstimateByEnsemble's
// answer). Scores are shifted so the best is 0 after every scan; the
// choice does not depend on the shift.
//
// With a candidate check (CandidateCheck: how well a pose explains the
// scan, e.g. RangeProfileNets::Check, networks that predict what a laser
// sees at a position) every candidate is first moved to a local best of the
// check (RefineByCheck) and scored s_t(c) + check_weight * check(c); the
// 'carry' candidates of best path score also stay candidates at the next
// scan, where the refinement moves them with the robot. The networks then
// propose places, the check tells the place that explains the scan from
// one that merely looks alike (which the proposing classifiers cannot), and
// the carried candidates track it. Still no odometry, and no map at run
// time: the check's networks have learned what a laser sees in the map.
//
// With a pose refiner (PoseRefiner: e.g. ScanMatcher::Refine, scan matching
// against the map where one is at hand) the answer is moved to the
// refiner's pose before it is returned and carried: the vote chooses the
// place, the refiner fits the pose to the walls there.

#include <functional>
#include <span>
#include <vector>

#include "annloc/learned/responsible_nets.h"

namespace annloc {

struct SequenceVoteOptions {
  // Top speed of the robot (m/s, > 0): a path may move max_speed * dt
  // between scans without cost.
  double max_speed_mps = 1.0;
  // Movement allowed on top of that for the networks' own error (m, >= 0).
  double slack_m = 2.0;
  // Score lost per metre a step goes beyond reach (1/m, >= 0). One unit is
  // one member's full probability, so 1.5 makes a 0.67 m jump beyond reach
  // cost as much as one member's certainty. The value suits scans about
  // 0.2 s apart; scans farther apart gather evidence more slowly and call
  // for less (about 0.5 at 1 s).
  double jump_cost_per_m = 1.5;
  // Weight of the past path score at each scan (in [0, 1]): 1 is Viterbi's
  // own recursion (the whole past counts, a wrong path is left once its
  // deficit exceeds a jump's cost); 0 is the per-scan choice; in between
  // old evidence fades (over about 1 / (1 - memory) scans).
  double memory = 1.0;
  // Candidates per member and scan (EnsembleHypotheses' per_member, >= 1)
  // and their least region probability (in [0, 1]). The work per scan
  // grows with members * per_member.
  int per_member = 24;
  double min_probability = 0.0;
  // Weight of the candidate check (SequenceVote's 'check', >= 0): a
  // candidate's score becomes s_t(c) + check_weight * check(c, scan). With
  // no check given (or 0): the ensemble score alone.
  double check_weight = 20.0;
  // Checks per candidate for its refinement (RefineByCheck; >= 0, 0: off)
  // and the refinement's first steps (m and rad, > 0).
  int refine_evaluations = 48;
  double refine_step_m = 0.25;
  double refine_step_rad = 0.1;
  // Candidates of best path score carried to the next scan as candidates of
  // their own, scored there like the networks' (>= 0; only with a check
  // and check_weight > 0).
  int carry = 8;

  void Validate() const;  // InputError naming the field ("sequence.memory", ...)
};

// One step of the recursion above on given candidates: the path scores of
// 'now' (same order), from the previous scan's candidates and path scores
// ('prev' and 'prev_score' of equal size; both empty at the start: then the
// path score is the candidate's own score). Not shifted. 'dt_s' >= 0.
std::vector<double> SequenceVoteStep(std::span<const EnsembleEstimate> prev,
                                     std::span<const double> prev_score,
                                     std::span<const EnsembleEstimate> now, double dt_s,
                                     const SequenceVoteOptions& options);

// A check of a candidate pose (map frame) against the scan it came from, in
// [0, 1] (1: the scan is what that pose would see). Called from the vote's
// thread only.
using CandidateCheck = std::function<double(const Pose2D& pose, std::span<const float> ranges)>;

// A local refinement of the vote's answer (map frame) for the scan it came
// from; returns the refined pose (or the given one). Called from the
// vote's thread only.
using PoseRefiner = std::function<Pose2D(const Pose2D& pose, std::span<const float> ranges)>;

// Moves 'pose' to a local best of check(pose, ranges) by a compass
// (pattern) search (Hooke & Jeeves, J. ACM 8(2), 1961; Kolda, Lewis &
// Torczon, SIAM Review 45(3), 2003): the best of the 6 moves +-step in x,
// y and heading if it improves the check, else both steps halve, until
// they have halved 5 times (to 1/32: 8 mm and 0.18 degrees by default) or
// options.refine_evaluations checks beyond the first are spent (whole
// rounds of 6); first steps options.refine_step_m / refine_step_rad.
// Returns the check at the final pose; never lowers it.
double RefineByCheck(const CandidateCheck& check, std::span<const float> ranges,
                     const SequenceVoteOptions& options, Pose2D& pose);

class SequenceVote {
 public:
  // 'members' must outlive the vote; throws InputError when it is empty or
  // the options are out of range. 'check' (optional) rescores every
  // candidate with options.check_weight; 'refine' (optional) moves each
  // answer (see above).
  SequenceVote(std::span<const ResponsibleNets> members, SequenceVoteOptions options,
               CandidateCheck check = {}, PoseRefiner refine = {});

  // The scan's answer: the candidate of best path score (in .score its
  // ensemble score plus the weighted check; member -1 for a carried one),
  // refined when a refiner is given.
  // 'dt_s': seconds since the previous Update (>= 0; ignored on the first
  // one after construction or Reset).
  EnsembleEstimate Update(std::span<const float> ranges, double dt_s);
  // Forgets the path (the next Update starts afresh).
  void Reset();

 private:
  std::span<const ResponsibleNets> members_;
  SequenceVoteOptions options_;
  CandidateCheck check_;
  PoseRefiner refine_;
  std::vector<EnsembleEstimate> prev_;
  std::vector<double> prev_score_;
  std::vector<Pose2D> carried_;
};

}  // namespace annloc

#endif  // ANNLOC_LEARNED_SEQUENCE_VOTE_H_
