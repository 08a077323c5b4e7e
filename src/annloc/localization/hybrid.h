#ifndef ANNLOC_LOCALIZATION_HYBRID_H_
#define ANNLOC_LOCALIZATION_HYBRID_H_

// Hybrid localization: MCL whose proposal mixes in particles drawn around an
// absolute pose measurement (the neural network's scan -> pose estimate,
// through PoseMeasurementSource) when the filter is uncertain or disagrees
// with the measurement. This is sensor resetting localization (S. Lenser and
// M. Veloso, "Sensor Resetting Localization for Poorly Modelled Mobile Robots",
// ICRA 2000) with the network in place of the sensor-derived pose
// distribution, and related to Mixture-MCL's dual proposal (Thrun, Fox,
// Burgard & Dellaert, AIJ 128, 2001). It gives global localization and kidnap
// recovery in a few scans with a tracking-size particle budget.
//
// At every filter update, after the motion update and before weighting, the
// source is asked for its candidate poses z_1..z_m of the scan (m >= 1 when
// the network has alternatives, e.g. the responsible networks' next regions).
// If the filter is uncertain (its heaviest-cluster confidence is low or its
// spread large, or the per-beam likelihood's fast average fell well below
// the slow one), or z_1 is confident and the filter's estimate is far from
// every z_j, a fraction of the particles (chosen at random) is replaced by
// draws from the mixture of N(z_j, R'_j) with R'_j the measurement
// covariance, scaled and floored. The sensor update then weights
// old and new particles alike, so wrong proposals die at the next
// resampling. (The injected particles are weighted by the scan they came
// from: the same evidence counts twice for them, as in sensor resetting.)
// "Lost" has a hysteresis (lost_hold_updates), refills the particle budget
// that KLD sampling shrank (lost_full_budget), and is also entered when the
// network disagrees consistently for several updates (disagree_hold_updates).
//
// Hypothesis tracks (track_window > 0): one scan cannot tell a look-alike
// place from the robot's, and fresh proposals compete badly with a cluster
// the filter has already refined. So the candidates also start tracks: a
// pose moved by the odometry and refined on each scan by a small hill climb
// on the scan likelihood, scored by the scan log-likelihood it accumulates
// over the last track_window scans (the filter's own estimate is one track
// too). When one track has outscored every other by track_switch_margin over
// a full window while the filter is elsewhere, the filter is re-seeded
// around it; the beaten track lives on, so a wrong switch is undone once its
// place explains the scans worse. This is multi-hypothesis tracking
// (I. J. Cox and J. J. Leonard, "Modeling a dynamic environment using a
// Bayesian multiple hypothesis approach", AIJ 66, 1994; P. Jensfelt and
// S. Kristensen, "Active global localization for a mobile robot using
// multiple hypothesis tracking", IEEE T-RA 17(5), 2001) over the network's
// candidates, scored as a sequence of scans rather than one.

#include <cstdint>
#include <string>
#include <vector>

#include "annloc/localization/mcl.h"

namespace annloc {

struct HybridOptions {
  // The underlying filter. Defaults as MclOptions, but resampling at every
  // update (nav2's resample_interval 1) and at most 2000 particles.
  MclOptions mcl = [] {
    MclOptions o;
    o.resample_interval = 1;
    o.max_particles = 2000;
    return o;
  }();
  // Fraction of the particles replaced by proposals when triggered, (0, 1].
  double proposal_fraction = 0.3;
  // Measurements below this confidence are ignored, [0, 1].
  double min_source_confidence = 0.5;
  // "Uncertain": filter confidence below uncertain_confidence ([0, 1];
  // "lost"), or position spread above uncertain_spread_m (m, > 0), or
  // w_fast / w_slow below likelihood_ratio ([0, 1]; the averages use
  // likelihood_alpha_slow < likelihood_alpha_fast, in (0, 1]).
  double uncertain_confidence = 0.3;
  double uncertain_spread_m = 0.5;
  double likelihood_ratio = 0.7;
  double likelihood_alpha_slow = 0.01;
  double likelihood_alpha_fast = 0.3;
  // "Disagrees": the measurement is farther than disagree_distance_m (m,
  // > 0) or disagree_angle (rad, > 0) from the filter's estimate.
  double disagree_distance_m = 1.0;
  double disagree_angle = DegToRad(45.0);
  // Proposal covariance = proposal_cov_scale (> 0) * R, with standard
  // deviations at least min_proposal_stddev_xy (m, >= 0) and
  // min_proposal_stddev_theta (rad, >= 0).
  double proposal_cov_scale = 1.0;
  double min_proposal_stddev_xy = 0.1;
  double min_proposal_stddev_theta = DegToRad(5.0);
  // Several candidates (PoseMeasurementSource::Hypotheses): at most
  // max_hypotheses ([1, 100]) of them are used, the first (the source's
  // answer) and the alternatives with confidence >= min_hypothesis_confidence
  // ([0, 1]). When the filter is uncertain they are all proposed, even if the
  // first is below min_source_confidence: the sensor update, not the network,
  // decides between them. The injected particles are split in proportion to
  // the candidates' confidences, each getting at least min_hypothesis_share
  // ([0, 1]) of them. A disagreement alone (the filter is sure of itself)
  // triggers only when the first candidate is confident and the filter's
  // estimate is far from every candidate.
  int max_hypotheses = 4;
  double min_hypothesis_confidence = 0.02;
  double min_hypothesis_share = 0.1;
  // The injected particles' share of the belief, as in a mixture: about
  // proposal_fraction when the filter is lost (confidence below
  // uncertain_confidence: global start, several modes; sensor resetting);
  // on a likelihood drop (w_fast / w_slow below likelihood_ratio) augmented
  // MCL's 1 - w_fast / w_slow (Thrun et al. table 8.3), within
  // [disagree_mass, proposal_fraction]; for the other triggers (a wide
  // cluster, a disagreement) only disagree_mass ([0, 1]). A filter that is
  // sure of itself then gives way only if the proposals explain the scan
  // 1 / disagree_mass times better than its own particles: e^20.7 at 1e-9,
  // about 0.35 nats per beam at 60 beams. A kidnapping does so within a scan
  // or two; a confidently wrong network at a look-alike place does not.
  double disagree_mass = 1e-9;
  // Hysteresis of "lost": the filter counts as lost for this many further
  // updates (an integer in [0, 1000]; 0 = only while its confidence is low)
  // after its confidence was last below uncertain_confidence. From a global
  // start on a large map one scan's weights can pile the belief onto a
  // single particle (confidence near 1, KLD then shrinks the set to its
  // minimum) at a look-alike place; held lost, the network's candidates
  // keep proposal_fraction of the belief until the scans have decided.
  int lost_hold_updates = 5;
  // When lost, first grow the particle set back to mcl.max_particles
  // (copies of random particles) so that proposal_fraction is a share of
  // the full budget, not of the few particles KLD sampling kept.
  bool lost_full_budget = true;
  // A persistent disagreement counts as lost: after this many updates in a
  // row (an integer in [0, 1000]; 0 = never) at which the network's first
  // candidate is confident, far from the filter (disagree_distance_m,
  // disagree_angle) and close (the same thresholds) to its own previous
  // answer moved by the odometry. A network that keeps placing the robot at
  // one consistent place elsewhere is evidence that accumulates, which the
  // single-scan disagree_mass cannot weigh; the scans still decide between
  // the proposals and the old track. Off by default: with a network that is
  // often wrong it pulls correct tracks away.
  int disagree_hold_updates = 0;
  // The network as a starter only: once the filter has been sure of itself
  // (confidence >= settle_confidence, in [0, 1], and not held lost) for
  // settle_updates filter updates in a row (an integer in [0, 100000]; 0 =
  // never), the hybrid neither asks the source nor proposes until the next
  // Reset / ResetGlobal: it runs as plain MCL (whose own recovery, if
  // configured, is then the only one, unless wake_likelihood_ratio wakes
  // the hybrid). For a network that is good enough to find the robot but
  // too often confidently wrong to be trusted while the filter tracks, such
  // as one trained on simulated scans and run on a real laser.
  int settle_updates = 0;
  double settle_confidence = 0.9;
  // Waking up after settling, for kidnap recovery: a settled hybrid whose
  // per-beam likelihood's fast average stays below wake_likelihood_ratio
  // ([0, 1]; 0 = never) times the slow one for wake_updates filter updates
  // in a row (an integer in [1, 1000]) counts as lost and asks the network
  // again (sensor resetting, as after a global start) until it settles
  // anew. The threshold sits well below augmented MCL's likelihood_ratio:
  // real scans fit a built map less well, so the ratio of a correct track
  // dips far (HybridStats::min_settled_likelihood_ratio reports how far),
  // while a kidnapping drives it towards the likelihood of a wrong place.
  double wake_likelihood_ratio = 0.25;
  int wake_updates = 2;
  // Hypothesis tracks: track_window ([0, 100]; 0 = off) scans of
  // accumulated likelihood decide between tracks; at most max_tracks
  // ([1, 100]) are kept. Scores are the scan log-likelihood per beam of the
  // sensor model's beam subset (nats, the mean over the scans two tracks
  // have in common). A candidate farther than track_merge_distance_m (m,
  // > 0) or track_merge_angle (rad, > 0) from every track starts one when
  // its refined score is within track_admit_margin (nats per beam, > 0) of
  // the best track's last one; a track more than track_prune_margin (nats
  // per beam, > 0) below the best is dropped, and of two tracks that meet
  // the younger one. A track whose full window beats every other by
  // track_switch_margin (nats per beam, >= 0) re-seeds the filter when the
  // filter's estimate is not on it. Refinement: at most track_refine_steps
  // ([1, 1000]) likelihood evaluations per track and scan, a hill climb in
  // x, y and heading from steps of track_refine_step_m (m, > 0) and
  // track_refine_step_theta (rad, > 0), halved when no step improves.
  int track_window = 4;
  int max_tracks = 12;
  double track_merge_distance_m = 0.3;
  double track_merge_angle = DegToRad(15.0);
  double track_admit_margin = 0.5;
  double track_prune_margin = 0.4;
  double track_switch_margin = 0.02;
  int track_refine_steps = 24;
  double track_refine_step_m = 0.1;
  double track_refine_step_theta = DegToRad(3.0);

  // Throws InputError naming the bad key ("hybrid: ...").
  void Validate() const;
};

struct HybridStats {
  long measurements = 0;
  long injections = 0;
  long injected_particles = 0;
  long hypotheses = 0;  // candidates proposed, summed over injections
  // Filter updates (since the last reset) before the hybrid last settled
  // (settle_updates); -1: not settled now (not yet, or woken since).
  long settled_after_updates = -1;
  // Times a settled hybrid woke up (wake_likelihood_ratio) since the last
  // reset.
  long wakes = 0;
  // The least w_fast / w_slow seen while settled (1 when never settled):
  // how close a track came to waking.
  double min_settled_likelihood_ratio = 1.0;
  // Times the filter was re-seeded on a dominant hypothesis track, and the
  // tracks alive after the last update.
  long track_switches = 0;
  long tracks = 0;
  // Why the last injection happened.
  bool last_uncertain = false;
  bool last_disagreed = false;
};

// The source must outlive the localizer. Thread-compatible.
class HybridLocalizer : public MclLocalizer {
 public:
  HybridLocalizer(const OccupancyGrid& grid, const LaserOptions& laser,
                  const HybridOptions& options, PoseMeasurementSource* source,
                  std::shared_ptr<const DistanceMap> distance_map = nullptr);

  std::string name() const override { return "hybrid"; }
  void Reset(const Pose2D& initial, const Eigen::Matrix3d& cov) override;
  void ResetGlobal() override;

  const HybridOptions& hybrid_options() const { return hybrid_; }
  const HybridStats& hybrid_stats() const { return hstats_; }

 protected:
  void BeforeMeasurement(const LaserScan& scan) override;

 private:
  // A hypothesis track: a pose moved by the odometry and refined on every
  // scan, and its per-beam scan log-likelihoods, the last at the back.
  struct Track {
    Pose2D pose;
    std::vector<double> scores;  // at most track_window
    long born = 0;               // updates_since_reset_ when it started
  };
  // The network's part: asks the source and injects proposals; 'hyps' gets
  // the usable candidates when the source was asked.
  void Propose(const LaserScan& scan, std::vector<PoseEstimate>* hyps);
  // The tracks' part: moves, refines, admits, prunes and may re-seed.
  void UpdateTracks(const LaserScan& scan, const std::vector<PoseEstimate>& hyps);
  // Hill climb on the per-beam scan log-likelihood; returns the score.
  double Refine(const LaserScan& scan, Pose2D* pose);
  void ResetHybridState();

  HybridOptions hybrid_;
  PoseMeasurementSource* source_;
  HybridStats hstats_;
  double w_slow_ = 0.0;
  double w_fast_ = 0.0;
  // Whether stats_.w_avg holds the likelihood of an update since the reset.
  bool have_previous_ = false;
  int lost_hold_ = 0;  // updates still counted as lost (lost_hold_updates)
  // Persistent disagreement (disagree_hold_updates): the run length, and
  // the network's last first candidate (when it was confident).
  int disagree_run_ = 0;
  bool have_network_ = false;
  Pose2D network_pose_;
  std::vector<uint8_t> injected_;  // per particle, this update (scratch)
  // settle_updates: confident updates in a row, updates since the reset,
  // and whether the hybrid has settled.
  int settle_run_ = 0;
  long updates_since_reset_ = 0;
  bool settled_ = false;
  int wake_run_ = 0;  // settled updates in a row with a low likelihood ratio
  std::vector<Track> tracks_;
  double beams_used_ = 1.0;  // beams of the sensor model's subset
};

}  // namespace annloc

#endif  // ANNLOC_LOCALIZATION_HYBRID_H_
