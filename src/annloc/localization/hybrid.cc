#include "annloc/localization/hybrid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "annloc/common/error.h"

namespace annloc {
namespace {

std::shared_ptr<const DistanceMap> OrMake(std::shared_ptr<const DistanceMap> dm,
                                          const OccupancyGrid& grid, const MclOptions& o) {
  if (dm || o.sensor.type != SensorModelType::kLikelihoodField) return dm;
  Require(!grid.empty(), "hybrid: empty grid");
  return std::make_shared<const DistanceMap>(grid, o.sensor.max_distance,
                                             o.sensor.unknown_is_occupied);
}

}  // namespace

void HybridOptions::Validate() const {
  mcl.Validate();
  auto unit = [](double v, const char* key) {
    Require(std::isfinite(v) && v >= 0 && v <= 1,
            std::string("hybrid: '") + key + "' must be in [0, 1]");
  };
  Require(std::isfinite(proposal_fraction) && proposal_fraction > 0 && proposal_fraction <= 1,
          "hybrid: 'proposal_fraction' must be in (0, 1]");
  unit(min_source_confidence, "min_source_confidence");
  unit(uncertain_confidence, "uncertain_confidence");
  unit(likelihood_ratio, "likelihood_ratio");
  Require(std::isfinite(uncertain_spread_m) && uncertain_spread_m > 0,
          "hybrid: 'uncertain_spread_m' must be > 0");
  Require(likelihood_alpha_slow > 0 && likelihood_alpha_slow < likelihood_alpha_fast &&
              likelihood_alpha_fast <= 1,
          "hybrid: need 0 < 'likelihood_alpha_slow' < 'likelihood_alpha_fast' <= 1");
  Require(std::isfinite(disagree_distance_m) && disagree_distance_m > 0,
          "hybrid: 'disagree_distance_m' must be > 0");
  Require(std::isfinite(disagree_angle) && disagree_angle > 0,
          "hybrid: 'disagree_angle' must be > 0");
  Require(std::isfinite(proposal_cov_scale) && proposal_cov_scale > 0,
          "hybrid: 'proposal_cov_scale' must be > 0");
  Require(std::isfinite(min_proposal_stddev_xy) && min_proposal_stddev_xy >= 0,
          "hybrid: 'min_proposal_stddev_xy' must be >= 0");
  Require(std::isfinite(min_proposal_stddev_theta) && min_proposal_stddev_theta >= 0,
          "hybrid: 'min_proposal_stddev_theta' must be >= 0");
  Require(max_hypotheses >= 1 && max_hypotheses <= 100,
          "hybrid: 'max_hypotheses' must be in [1, 100]");
  unit(min_hypothesis_confidence, "min_hypothesis_confidence");
  unit(min_hypothesis_share, "min_hypothesis_share");
  unit(disagree_mass, "disagree_mass");
  Require(lost_hold_updates >= 0 && lost_hold_updates <= 1000,
          "hybrid: 'lost_hold_updates' must be in [0, 1000]");
  Require(disagree_hold_updates >= 0 && disagree_hold_updates <= 1000,
          "hybrid: 'disagree_hold_updates' must be in [0, 1000]");
  Require(settle_updates >= 0 && settle_updates <= 100000,
          "hybrid: 'settle_updates' must be in [0, 100000]");
  unit(settle_confidence, "settle_confidence");
  unit(wake_likelihood_ratio, "wake_likelihood_ratio");
  Require(wake_updates >= 1 && wake_updates <= 1000, "hybrid: 'wake_updates' must be in [1, 1000]");
  Require(track_window >= 0 && track_window <= 100, "hybrid: 'track_window' must be in [0, 100]");
  Require(max_tracks >= 1 && max_tracks <= 100, "hybrid: 'max_tracks' must be in [1, 100]");
  auto positive = [](double v, const char* key) {
    Require(std::isfinite(v) && v > 0, std::string("hybrid: '") + key + "' must be > 0");
  };
  positive(track_merge_distance_m, "track_merge_distance_m");
  positive(track_merge_angle, "track_merge_angle");
  positive(track_admit_margin, "track_admit_margin");
  positive(track_prune_margin, "track_prune_margin");
  Require(std::isfinite(track_switch_margin) && track_switch_margin >= 0,
          "hybrid: 'track_switch_margin' must be >= 0");
  Require(track_refine_steps >= 1 && track_refine_steps <= 1000,
          "hybrid: 'track_refine_steps' must be in [1, 1000]");
  positive(track_refine_step_m, "track_refine_step_m");
  positive(track_refine_step_theta, "track_refine_step_theta");
}

HybridLocalizer::HybridLocalizer(const OccupancyGrid& grid, const LaserOptions& laser,
                                 const HybridOptions& options, PoseMeasurementSource* source,
                                 std::shared_ptr<const DistanceMap> distance_map)
    : MclLocalizer(grid, laser, options.mcl, OrMake(std::move(distance_map), grid, options.mcl)),
      hybrid_(options),
      source_(source) {
  hybrid_.Validate();
  Require(source_ != nullptr, "hybrid: needs a pose measurement source");
  beams_used_ = static_cast<double>(
      std::max<size_t>(1, EvenBeamSubset(laser.beams, options.mcl.sensor.max_beams).size()));
}

void HybridLocalizer::ResetHybridState() {
  settle_run_ = 0;
  updates_since_reset_ = 0;
  settled_ = false;
  hstats_.settled_after_updates = -1;
  hstats_.wakes = 0;
  hstats_.min_settled_likelihood_ratio = 1.0;
  wake_run_ = 0;
  w_slow_ = w_fast_ = 0.0;
  have_previous_ = false;
  lost_hold_ = 0;
  disagree_run_ = 0;
  have_network_ = false;
  tracks_.clear();
  hstats_.track_switches = 0;
  hstats_.tracks = 0;
}

void HybridLocalizer::Reset(const Pose2D& initial, const Eigen::Matrix3d& cov) {
  MclLocalizer::Reset(initial, cov);
  ResetHybridState();
}

void HybridLocalizer::ResetGlobal() {
  MclLocalizer::ResetGlobal();
  ResetHybridState();
}

void HybridLocalizer::BeforeMeasurement(const LaserScan& scan) {
  std::vector<PoseEstimate> hyps;
  Propose(scan, &hyps);
  if (hybrid_.track_window > 0) UpdateTracks(scan, hyps);
  hstats_.tracks = static_cast<long>(tracks_.size());
}

void HybridLocalizer::Propose(const LaserScan& scan, std::vector<PoseEstimate>* hyps_out) {
  // Fold the previous update's per-beam likelihood into our averages.
  if (have_previous_ && stats_.w_avg > 0) {
    if (w_slow_ == 0.0) {
      w_slow_ = w_fast_ = stats_.w_avg;
    } else {
      w_slow_ += hybrid_.likelihood_alpha_slow * (stats_.w_avg - w_slow_);
      w_fast_ += hybrid_.likelihood_alpha_fast * (stats_.w_avg - w_fast_);
    }
  }
  have_previous_ = true;
  // Settling (settle_updates): the last update's confidence, and whether
  // it was held lost.
  ++updates_since_reset_;
  // A settled hybrid wakes when the map stops explaining the scans (a
  // kidnapping): from then on it counts as lost, so the network's
  // candidates get proposal_fraction of the belief, and it settles again
  // once the filter has been sure of itself for settle_updates updates.
  if (settled_) {
    if (w_slow_ > 0) {
      hstats_.min_settled_likelihood_ratio =
          std::min(hstats_.min_settled_likelihood_ratio, w_fast_ / w_slow_);
    }
    const bool low = w_slow_ > 0 && w_fast_ / w_slow_ < hybrid_.wake_likelihood_ratio;
    wake_run_ = low ? wake_run_ + 1 : 0;
    if (wake_run_ < hybrid_.wake_updates) return;
    settled_ = false;
    settle_run_ = 0;
    wake_run_ = 0;
    ++hstats_.wakes;
    hstats_.settled_after_updates = -1;
    lost_hold_ = hybrid_.lost_hold_updates + 1;
  }
  if (hybrid_.settle_updates > 0 && !settled_) {
    const bool sure = estimate_.confidence >= hybrid_.settle_confidence && lost_hold_ == 0 &&
                      updates_since_reset_ > 1;
    settle_run_ = sure ? settle_run_ + 1 : 0;
    if (settle_run_ >= hybrid_.settle_updates) {
      settled_ = true;
      hstats_.settled_after_updates = updates_since_reset_;
    }
  }
  if (settled_) return;
  // The usable candidates: finite, the first always, the others above the
  // confidence floor, at most max_hypotheses.
  std::vector<PoseEstimate>& hyps = *hyps_out;
  for (PoseEstimate& z : source_->Hypotheses(scan)) {
    if (static_cast<int>(hyps.size()) >= hybrid_.max_hypotheses) break;
    if (!z.valid || !z.pose.IsFinite() || !z.covariance.allFinite()) continue;
    z.confidence = std::clamp(z.confidence, 0.0, 1.0);
    if (!hyps.empty() && z.confidence < hybrid_.min_hypothesis_confidence) continue;
    hyps.push_back(z);
  }
  if (hyps.empty()) return;
  ++hstats_.measurements;
  const PoseEstimate& z = hyps.front();
  const bool confident = z.confidence >= hybrid_.min_source_confidence;
  // The filter's view: the last estimate moved by odometry, with the spread
  // of the last update.
  const PoseEstimate& f = estimate_;
  const double spread = std::sqrt(std::max(0.0, f.covariance(0, 0) + f.covariance(1, 1)));
  // Lost: the heaviest cluster holds little of the belief (global start,
  // several modes). The other signals - the per-beam likelihood's fast
  // average well below the slow one (augmented MCL's kidnap signal, Thrun
  // et al. 8.3.5; but its level also varies from place to place), one wide
  // cluster (as along a corridor), a confident network far from the
  // filter - propose too, but with only disagree_mass of the belief.
  // A filter that was lost within the last lost_hold_updates updates still
  // counts as lost: one scan's weights can pile the whole belief onto one
  // particle (KLD then shrinks the set to its minimum), and that confidence
  // says nothing until the cluster has held against the proposals a while.
  if (f.confidence < hybrid_.uncertain_confidence) {
    lost_hold_ = hybrid_.lost_hold_updates + 1;
  }
  bool lost = lost_hold_ > 0;
  if (lost_hold_ > 0) --lost_hold_;
  const bool kidnap_signal = w_slow_ > 0 && w_fast_ / w_slow_ < hybrid_.likelihood_ratio;
  const bool wide = spread > hybrid_.uncertain_spread_m;
  const Pose2D& moved = predicted_pose_;
  const bool disagrees =
      confident && std::none_of(hyps.begin(), hyps.end(), [&](const auto& h) {
        return std::hypot(h.pose.x - moved.x, h.pose.y - moved.y) <= hybrid_.disagree_distance_m &&
               std::abs(AngleDiff(h.pose.theta, moved.theta)) <= hybrid_.disagree_angle;
      });
  // A persistent disagreement: the network's confident first candidate has
  // disagreed with the filter at disagree_hold_updates updates in a row,
  // each time agreeing (within disagree_distance_m / disagree_angle) with
  // its previous answer moved by the odometry. Sensor resetting then starts
  // (the filter counts as lost): the proposals get proposal_fraction of the
  // belief and the scans decide between them and the old track.
  const Pose2D step = Between(f.pose, moved);
  const bool self_consistent = have_network_ && [&] {
    const Pose2D expected = network_pose_ * step;
    return std::hypot(z.pose.x - expected.x, z.pose.y - expected.y) <=
               hybrid_.disagree_distance_m &&
           std::abs(AngleDiff(z.pose.theta, expected.theta)) <= hybrid_.disagree_angle;
  }();
  disagree_run_ = (disagrees && self_consistent) ? disagree_run_ + 1 : (disagrees ? 1 : 0);
  have_network_ = confident;
  network_pose_ = z.pose;
  if (hybrid_.disagree_hold_updates > 0 && disagree_run_ >= hybrid_.disagree_hold_updates &&
      !lost) {
    lost_hold_ = hybrid_.lost_hold_updates;
    lost = true;
    disagree_run_ = 0;
  }
  const bool uncertain = lost || kidnap_signal || wide;
  // A lone unconfident candidate is no evidence.
  if (!(uncertain || disagrees) || !(confident || hyps.size() > 1)) return;

  // Lost: KLD sampling may have shrunk the set to a few particles around
  // one (possibly wrong) particle; the proposals then get a share of the
  // full budget. The set is grown to max_particles by copies of random
  // particles (the belief is unchanged up to sampling) before the
  // replacement.
  if (lost && hybrid_.lost_full_budget) {
    const size_t have = poses_.size();
    const size_t want = static_cast<size_t>(options().max_particles);
    for (size_t i = have; i < want; ++i) {
      const size_t j = UniformIndex(rng_, have);
      poses_.push_back(poses_[j]);
      weights_.push_back(weights_[j]);
    }
  }
  const size_t n = poses_.size();
  const size_t k =
      std::max<size_t>(1, static_cast<size_t>(std::lround(hybrid_.proposal_fraction * n)));
  // Particles per candidate: proportional to confidence, floored at
  // min_hypothesis_share of k; the first takes the rounding remainder.
  double total_conf = 0.0;
  for (const PoseEstimate& h : hyps) total_conf += h.confidence;
  std::vector<size_t> counts(hyps.size(), 0);
  size_t assigned = 0;
  for (size_t j = 1; j < hyps.size(); ++j) {
    const double share =
        std::max(hybrid_.min_hypothesis_share,
                 total_conf > 0 ? hyps[j].confidence / total_conf : 1.0 / hyps.size());
    counts[j] = std::min(k - assigned, static_cast<size_t>(std::lround(share * k)));
    assigned += counts[j];
  }
  counts[0] = k - assigned;

  const double vxy = hybrid_.min_proposal_stddev_xy * hybrid_.min_proposal_stddev_xy;
  const double vt = hybrid_.min_proposal_stddev_theta * hybrid_.min_proposal_stddev_theta;
  injected_.assign(n, 0);
  Pose2D draw;
  for (size_t h = 0; h < hyps.size(); ++h) {
    Eigen::Matrix3d cov = hybrid_.proposal_cov_scale * hyps[h].covariance;
    cov(0, 0) = std::max(cov(0, 0), vxy);
    cov(1, 1) = std::max(cov(1, 1), vxy);
    cov(2, 2) = std::max(cov(2, 2), vt);
    for (size_t j = 0; j < counts[h]; ++j) {
      const size_t i = UniformIndex(rng_, n);
      DrawGaussian(hyps[h].pose, cov, 1, &draw);
      poses_[i] = draw;
      injected_[i] = 1;
    }
  }
  // Mixture weights: the injected particles share 'mass' equally, the
  // others keep their relative weights in the rest.
  size_t injected = 0;
  double kept = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (injected_[i]) {
      ++injected;
    } else {
      kept += weights_[i];
    }
  }
  // Lost: sensor resetting (the injected particles' own share). On the
  // likelihood-drop signal: augmented MCL's injection probability
  // max(0, 1 - w_fast / w_slow) (Thrun et al. table 8.3), floored at
  // disagree_mass, capped at that share. Otherwise disagree_mass.
  const double share = static_cast<double>(injected) / static_cast<double>(n);
  const double augmented = w_slow_ > 0 ? std::max(0.0, 1.0 - w_fast_ / w_slow_) : 0.0;
  const double mass = (lost || kept <= 0.0 || injected == n) ? share
                      : kidnap_signal ? std::clamp(augmented, hybrid_.disagree_mass, share)
                                      : hybrid_.disagree_mass;
  const double w_injected = mass / static_cast<double>(injected);
  const double w_scale = kept > 0.0 ? (1.0 - mass) / kept : 0.0;
  for (size_t i = 0; i < n; ++i) {
    weights_[i] = injected_[i] ? w_injected : weights_[i] * w_scale;
  }
  ++hstats_.injections;
  hstats_.injected_particles += static_cast<long>(k);
  hstats_.hypotheses += static_cast<long>(hyps.size());
  hstats_.last_uncertain = uncertain;
  hstats_.last_disagreed = disagrees;
}

double HybridLocalizer::Refine(const LaserScan& scan, Pose2D* pose) {
  const auto score = [&](const Pose2D& p) { return ScanLogLikelihood(p, scan) / beams_used_; };
  double best = score(*pose);
  double sxy = hybrid_.track_refine_step_m;
  double sth = hybrid_.track_refine_step_theta;
  int evals = 1;
  // Coordinate hill climb: the six moves of one step size, then half the
  // step when none improved.
  while (evals < hybrid_.track_refine_steps) {
    bool improved = false;
    for (int m = 0; m < 6 && evals < hybrid_.track_refine_steps; ++m) {
      Pose2D q = *pose;
      const double sign = (m % 2 == 0) ? 1.0 : -1.0;
      if (m < 2) {
        q.x += sign * sxy;
      } else if (m < 4) {
        q.y += sign * sxy;
      } else {
        q.theta = NormalizeAngle(q.theta + sign * sth);
      }
      const double v = score(q);
      ++evals;
      if (v > best) {
        best = v;
        *pose = q;
        improved = true;
      }
    }
    if (!improved) {
      sxy *= 0.5;
      sth *= 0.5;
    }
  }
  return best;
}

void HybridLocalizer::UpdateTracks(const LaserScan& scan, const std::vector<PoseEstimate>& hyps) {
  const size_t window = static_cast<size_t>(hybrid_.track_window);
  const auto near = [&](const Pose2D& a, const Pose2D& b) {
    return std::hypot(a.x - b.x, a.y - b.y) <= hybrid_.track_merge_distance_m &&
           std::abs(AngleDiff(a.theta, b.theta)) <= hybrid_.track_merge_angle;
  };
  // Mean of the last 'n' scores.
  const auto mean = [](const Track& t, size_t n) {
    double sum = 0.0;
    for (size_t i = t.scores.size() - n; i < t.scores.size(); ++i) sum += t.scores[i];
    return sum / static_cast<double>(n);
  };
  // a's lead over b on the scans they have in common (at least one).
  const auto lead = [&](const Track& a, const Track& b) {
    const size_t n = std::min(a.scores.size(), b.scores.size());
    return mean(a, n) - mean(b, n);
  };
  const Pose2D& filter = predicted_pose_;
  const auto on_filter = [&] {
    return std::any_of(tracks_.begin(), tracks_.end(),
                       [&](const Track& t) { return near(t.pose, filter); });
  };
  // A settled filter with no rival left runs as plain MCL.
  if (settled_ && std::all_of(tracks_.begin(), tracks_.end(),
                              [&](const Track& t) { return near(t.pose, filter); })) {
    tracks_.clear();
    return;
  }
  // Move and refine the tracks.
  const Pose2D step = Between(estimate_.pose, predicted_pose_);
  double best_last = -std::numeric_limits<double>::infinity();
  for (Track& t : tracks_) {
    t.pose = t.pose * step;
    t.scores.push_back(Refine(scan, &t.pose));
    if (t.scores.size() > window) t.scores.erase(t.scores.begin());
    best_last = std::max(best_last, t.scores.back());
  }
  // Admit the filter's estimate and the candidates that start new places.
  const auto admit = [&](const Pose2D& start) {
    if (std::any_of(tracks_.begin(), tracks_.end(),
                    [&](const Track& t) { return near(t.pose, start); })) {
      return;
    }
    Track t;
    t.pose = start;
    t.born = updates_since_reset_;
    const double v = Refine(scan, &t.pose);
    if (v < best_last - hybrid_.track_admit_margin) return;
    t.scores.push_back(v);
    best_last = std::max(best_last, v);
    if (static_cast<int>(tracks_.size()) < hybrid_.max_tracks) {
      tracks_.push_back(std::move(t));
      return;
    }
    // Full: the new place replaces the worst track if it scores better.
    auto worst =
        std::min_element(tracks_.begin(), tracks_.end(), [&](const Track& a, const Track& b) {
          return mean(a, a.scores.size()) < mean(b, b.scores.size());
        });
    if (mean(*worst, worst->scores.size()) < v) *worst = std::move(t);
  };
  if (!on_filter()) admit(filter);
  for (const PoseEstimate& h : hyps) admit(h.pose);
  // Merge tracks that met (the older survives) and drop the beaten ones.
  std::vector<Track> kept;
  kept.reserve(tracks_.size());
  std::stable_sort(tracks_.begin(), tracks_.end(),
                   [](const Track& a, const Track& b) { return a.born < b.born; });
  for (Track& t : tracks_) {
    if (std::none_of(kept.begin(), kept.end(),
                     [&](const Track& k) { return near(k.pose, t.pose); }))
      kept.push_back(std::move(t));
  }
  tracks_.swap(kept);
  if (tracks_.empty()) return;
  size_t best = 0;
  for (size_t i = 1; i < tracks_.size(); ++i) {
    if (lead(tracks_[i], tracks_[best]) > 0) best = i;
  }
  const Track leader = tracks_[best];
  tracks_.erase(
      std::remove_if(tracks_.begin(), tracks_.end(),
                     [&](const Track& t) { return lead(leader, t) > hybrid_.track_prune_margin; }),
      tracks_.end());
  // A full window that beats every other track by the margin, away from the
  // filter: re-seed the filter there (the old place stays a track).
  if (leader.scores.size() < window || near(leader.pose, filter)) return;
  for (const Track& t : tracks_) {
    if (!near(t.pose, leader.pose) && lead(leader, t) < hybrid_.track_switch_margin) return;
  }
  const size_t n = std::max(poses_.size(), static_cast<size_t>(options().min_particles));
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  cov(0, 0) = cov(1, 1) = hybrid_.min_proposal_stddev_xy * hybrid_.min_proposal_stddev_xy;
  cov(2, 2) = hybrid_.min_proposal_stddev_theta * hybrid_.min_proposal_stddev_theta;
  poses_.resize(n);
  DrawGaussian(leader.pose, cov, n, poses_.data());
  weights_.assign(n, 1.0 / static_cast<double>(n));
  lost_hold_ = 0;
  settle_run_ = 0;
  ++hstats_.track_switches;
}

}  // namespace annloc
