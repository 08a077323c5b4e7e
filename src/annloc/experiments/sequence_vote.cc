#include "annloc/experiments/sequence_vote.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

SequenceVote::SequenceVote(std::span<const ResponsibleNets> members, SequenceVoteOptions options)
    : members_(members), options_(options) {
  Require(!members_.empty(), "sequence vote: needs at least one responsible network");
  options_.Validate();
}

EnsembleEstimate SequenceVote::Update(std::span<const float> ranges, double dt_s) {
  std::vector<EnsembleEstimate> now =
      EnsembleHypotheses(members_, ranges, options_.per_member, options_.min_probability);
  std::vector<double> score =
      SequenceVoteStep(prev_, prev_score_, now, prev_.empty() ? 0.0 : dt_s, options_);
  // The first best wins ties: EnsembleHypotheses puts the per-scan vote
  // first, so with memory 0 this is EstimateByEnsemble's answer.
  const size_t best =
      static_cast<size_t>(std::max_element(score.begin(), score.end()) - score.begin());
  const double shift = score[best];
  for (double& s : score) s -= shift;
  const EnsembleEstimate answer = now[best];
  prev_ = std::move(now);
  prev_score_ = std::move(score);
  return answer;
}

void SequenceVote::Reset() {
  prev_.clear();
  prev_score_.clear();
}

}  // namespace annloc
