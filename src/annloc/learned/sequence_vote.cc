#include "annloc/learned/sequence_vote.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "annloc/common/error.h"

namespace annloc {

void SequenceVoteOptions::Validate() const {
  Require(std::isfinite(max_speed_mps) && max_speed_mps > 0, "sequence.max_speed_mps: must be > 0");
  Require(std::isfinite(slack_m) && slack_m >= 0, "sequence.slack_m: must be >= 0");
  Require(std::isfinite(jump_cost_per_m) && jump_cost_per_m >= 0,
          "sequence.jump_cost_per_m: must be >= 0");
  Require(std::isfinite(memory) && memory >= 0 && memory <= 1,
          "sequence.memory: must be in [0, 1]");
  Require(per_member >= 1, "sequence.per_member: must be >= 1");
  Require(std::isfinite(min_probability) && min_probability >= 0 && min_probability <= 1,
          "sequence.min_probability: must be in [0, 1]");
  Require(std::isfinite(check_weight) && check_weight >= 0, "sequence.check_weight: must be >= 0");
  Require(carry >= 0, "sequence.carry: must be >= 0");
  Require(refine_evaluations >= 0, "sequence.refine_evaluations: must be >= 0");
  Require(std::isfinite(refine_step_m) && refine_step_m > 0, "sequence.refine_step_m: must be > 0");
  Require(std::isfinite(refine_step_rad) && refine_step_rad > 0,
          "sequence.refine_step_rad: must be > 0");
}

std::vector<double> SequenceVoteStep(std::span<const EnsembleEstimate> prev,
                                     std::span<const double> prev_score,
                                     std::span<const EnsembleEstimate> now, double dt_s,
                                     const SequenceVoteOptions& options) {
  Require(prev.size() == prev_score.size(),
          "SequenceVoteStep: the previous candidates and scores differ in length");
  Require(std::isfinite(dt_s) && dt_s >= 0, "SequenceVoteStep: dt_s must be >= 0");
  const double reach = options.max_speed_mps * dt_s + options.slack_m;
  std::vector<double> score(now.size());
  for (size_t c = 0; c < now.size(); ++c) {
    double best_past = 0.0;
    if (!prev.empty()) {
      best_past = -std::numeric_limits<double>::infinity();
      for (size_t p = 0; p < prev.size(); ++p) {
        const double excess = std::max(0.0, Distance(prev[p].pose, now[c].pose) - reach);
        best_past = std::max(best_past, prev_score[p] - options.jump_cost_per_m * excess);
      }
    }
    score[c] = now[c].score + options.memory * best_past;
  }
  return score;
}

double RefineByCheck(const CandidateCheck& check, std::span<const float> ranges,
                     const SequenceVoteOptions& options, Pose2D& pose) {
  double fit = check(pose, ranges);
  double step_m = options.refine_step_m, step_rad = options.refine_step_rad;
  int halvings = 0;
  for (int used = 0; used + 6 <= options.refine_evaluations && halvings < 5; used += 6) {
    Pose2D best = pose;
    double best_fit = fit;
    for (int move = 0; move < 6; ++move) {
      Pose2D p = pose;
      const double sign = move % 2 ? -1.0 : 1.0;
      if (move < 2) {
        p.x += sign * step_m;
      } else if (move < 4) {
        p.y += sign * step_m;
      } else {
        p.theta = NormalizeAngle(p.theta + sign * step_rad);
      }
      const double f = check(p, ranges);
      if (f > best_fit) {
        best_fit = f;
        best = p;
      }
    }
    if (best_fit > fit) {
      pose = best;
      fit = best_fit;
    } else {
      step_m *= 0.5;
      step_rad *= 0.5;
      ++halvings;
    }
  }
  return fit;
}

SequenceVote::SequenceVote(std::span<const ResponsibleNets> members, SequenceVoteOptions options,
                           CandidateCheck check, PoseRefiner refine)
    : members_(members), options_(options), check_(std::move(check)), refine_(std::move(refine)) {
  Require(!members_.empty(), "sequence vote: needs at least one responsible network");
  options_.Validate();
}

EnsembleEstimate SequenceVote::Update(std::span<const float> ranges, double dt_s) {
  std::vector<EnsembleEstimate> now =
      EnsembleHypotheses(members_, ranges, options_.per_member, options_.min_probability, carried_);
  const bool checked = check_ && options_.check_weight > 0;
  if (checked) {
    for (EnsembleEstimate& c : now) {
      c.score += options_.check_weight * RefineByCheck(check_, ranges, options_, c.pose);
    }
  }
  std::vector<double> score =
      SequenceVoteStep(prev_, prev_score_, now, prev_.empty() ? 0.0 : dt_s, options_);
  // The first best wins ties: EnsembleHypotheses puts the per-scan vote
  // first, so with memory 0 this is EstimateByEnsemble's answer.
  const size_t best =
      static_cast<size_t>(std::max_element(score.begin(), score.end()) - score.begin());
  const double shift = score[best];
  for (double& s : score) s -= shift;
  if (refine_) now[best].pose = refine_(now[best].pose, ranges);
  const EnsembleEstimate answer = now[best];
  carried_.clear();
  if (checked && options_.carry > 0) {
    std::vector<size_t> order(now.size());
    for (size_t c = 0; c < order.size(); ++c) order[c] = c;
    const size_t keep = std::min(order.size(), static_cast<size_t>(options_.carry));
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(keep), order.end(),
                      [&](size_t a, size_t b) { return score[a] > score[b]; });
    for (size_t k = 0; k < keep; ++k) carried_.push_back(now[order[k]].pose);
  }
  prev_ = std::move(now);
  prev_score_ = std::move(score);
  return answer;
}

void SequenceVote::Reset() {
  carried_.clear();
  prev_.clear();
  prev_score_.clear();
}

}  // namespace annloc
