#include "annloc/learned/log_evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "annloc/common/error.h"
#include "annloc/common/random.h"
#include "annloc/learned/building.h"
#include "annloc/localization/scan_matcher.h"
#include "annloc/sensor/ray_caster.h"

namespace annloc {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Median(std::vector<double> v) { return v.empty() ? kNaN : Summarize(std::move(v)).median; }

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The least error of any answer of an ensemble's region networks.
double BestAnswer(std::span<const ResponsibleNets> ensemble, const Sample& smp) {
  double best = std::numeric_limits<double>::infinity();
  for (const ResponsibleNets& m : ensemble) {
    for (int k = 0; k < m.regions(); ++k) {
      best = std::min(best, Distance(m.RegionEstimate(k, smp.ranges), smp.pose));
    }
  }
  return best;
}

// The scans the sequence vote reads: every raw scan (all_scans with raw
// scans; a raw scan is unseen when the next paired scan is), else the
// paired ones. 'paired' is the scan's index in data.samples, -1 between.
struct VoteScan {
  std::span<const float> ranges;
  double time;
  int paired;
  bool unseen;
};
std::vector<VoteScan> VoteScans(const ReferenceLog& log, const Dataset& data,
                                const std::vector<bool>& unseen, bool all_scans) {
  std::vector<VoteScan> out;
  if (all_scans && !log.all_raw_scans.empty()) {
    size_t next = 0;
    for (size_t ri = 0; ri < log.all_raw_scans.size() && next < data.samples.size(); ++ri) {
      const LaserScan& raw = log.all_raw_scans[ri];
      if (static_cast<int>(raw.ranges.size()) != data.meta.laser.beams) {
        throw InputError(log.name + ": raw scan " + std::to_string(log.all_raw_first + ri) + " (" +
                         log.raw_name + ", from 0) has " + std::to_string(raw.ranges.size()) +
                         " ranges, the paired ones " + std::to_string(data.meta.laser.beams));
      }
      const bool is_paired = log.all_raw_truth[ri].has_value();
      out.push_back({raw.ranges, log.all_raw_times[ri], is_paired ? static_cast<int>(next) : -1,
                     unseen[next]});
      next += is_paired;
    }
  } else {
    for (size_t i = 0; i < data.samples.size(); ++i) {
      out.push_back({data.samples[i].ranges, log.times[i], static_cast<int>(i),
                     static_cast<bool>(unseen[i])});
    }
  }
  return out;
}

}  // namespace

SegmentSplitResult SegmentSplit(size_t n, int segments, int every, int offset) {
  Require(segments >= 1 && static_cast<size_t>(segments) <= n,
          "SegmentSplit: need 1 <= segments <= n");
  Require(every >= 2 && offset >= 0 && offset < every, "SegmentSplit: bad every/offset");
  SegmentSplitResult r;
  for (size_t i = 0; i < n; ++i) {
    const int seg = static_cast<int>(i * static_cast<size_t>(segments) / n);
    (seg % every == offset ? r.test : r.train).push_back(i);
  }
  return r;
}

LaserScan ClipScan(const LaserScan& scan, double max_range) {
  LaserScan out = scan;
  out.max_range = std::min(scan.max_range, max_range);
  const float m = static_cast<float>(out.max_range);
  for (float& r : out.ranges) r = std::min(r, m);
  return out;
}

double NoReturnFraction(const std::vector<PosedScan>& scans) {
  size_t no_return = 0, total = 0;
  for (const PosedScan& s : scans) {
    for (float v : s.scan.ranges) no_return += v >= s.scan.max_range ? 1 : 0;
    total += s.scan.size();
  }
  return total ? static_cast<double>(no_return) / total : 0.0;
}

Dataset ReferenceDataset(const ReferenceLog& log, const LaserOptions& laser,
                         const OccupancyGrid& grid) {
  Dataset d;
  d.meta.world_source = log.name;
  d.meta.laser = laser;
  d.meta.spec.pattern = "poses";
  d.meta.world_min = grid.MinCorner();
  d.meta.world_max = grid.MaxCorner();
  for (const PosedScan& s : log.scans) {
    Sample smp;
    smp.pose = s.robot_pose;
    smp.ranges = s.scan.ranges;
    d.samples.push_back(std::move(smp));
  }
  return d;
}

std::vector<Pose2D> DeadReckoningPoses(const ReferenceLog& log) {
  Require(log.raw_odometry.size() == log.scans.size() && !log.scans.empty(),
          "DeadReckoningPoses: needs one raw odometry pose per scan");
  const Pose2D start = log.scans.front().robot_pose;
  const Pose2D odo0 = log.raw_odometry.front();
  std::vector<Pose2D> out(log.scans.size());
  for (size_t i = 0; i < log.scans.size(); ++i) {
    out[i] = start * (odo0.inverse() * log.raw_odometry[i]);
  }
  return out;
}

ScanNetErrors EvaluateScanNet(const nn::Network& net, const ScanNetCodec& codec,
                              const Dataset& data, const std::vector<size_t>& idx) {
  ScanNetErrors e;
  for (size_t i : idx) {
    const ScanNetOutput o = codec.Predict(net, data.samples[i].ranges);
    const Pose2D est{o.x.value_or(kNaN), o.y.value_or(kNaN), o.theta.value_or(kNaN)};
    const Pose2D& t = data.samples[i].pose;
    e.estimates.push_back(est);
    e.position_m.push_back(std::hypot(est.x - t.x, est.y - t.y));
    e.heading_deg.push_back(HeadingErrorDeg(est.theta, t.theta));
  }
  return e;
}

void JitteredPoses(const std::vector<Pose2D>& poses, int repeats, double jitter_m, Rng& rng,
                   std::vector<Pose2D>& out) {
  for (int rep = 0; rep < repeats; ++rep) {
    for (Pose2D p : poses) {
      if (rep > 0) {
        p.x += Uniform(rng, -jitter_m, jitter_m);
        p.y += Uniform(rng, -jitter_m, jitter_m);
      }
      out.push_back(p);
    }
  }
}

PoseErrors EvaluateNets(const ResponsibleNets& nets, const Dataset& test) {
  PoseErrors e;
  size_t right = 0, top4 = 0;
  for (const Sample& s : test.samples) {
    const ResponsibleEstimate r = nets.Estimate(s.ranges);
    e.position_m.push_back(Distance(r.pose, s.pose));
    e.heading_deg.push_back(HeadingErrorDeg(r.pose.theta, s.pose.theta));
    const int truth_region = nets.split().Nearest(s.pose.translation());
    if (r.classified_region == truth_region) ++right;
    if (nets.regions() > 1) {
      const std::vector<double> p = nets.RegionProbabilities(s.ranges);
      int above = 0;  // regions more probable than the truth's
      for (double q : p) above += q > p[truth_region] ? 1 : 0;
      if (above < 4) ++top4;
    } else {
      ++top4;
    }
    double best = std::numeric_limits<double>::infinity();
    for (const ResponsibleEstimate& h : nets.Hypotheses(s.ranges, 4, 0.0)) {
      best = std::min(best, Distance(h.pose, s.pose));
    }
    e.best_of4_position_m.push_back(best);
  }
  e.region_accuracy = test.size() ? static_cast<double>(right) / test.size() : 1.0;
  e.region_top4_recall = test.size() ? static_cast<double>(top4) / test.size() : 1.0;
  return e;
}

MapFreeEvaluation EvaluateMapFree(const ReferenceLog& log, const Dataset& data,
                                  const SegmentSplitResult& split, const WorldSpec& world,
                                  std::span<const CellIndex> free, const MapFreeOptions& o,
                                  uint64_t seed, uint64_t log_index, int threads) {
  const OccupancyGrid& map = world.world.grid;
  const uint64_t bs = log_index;
  MapFreeEvaluation e;
  Dataset rtrain = data, rtest = data;
  rtrain.samples.clear();
  rtest.samples.clear();
  for (size_t i : split.train) rtrain.samples.push_back(data.samples[i]);
  for (size_t i : split.test) rtest.samples.push_back(data.samples[i]);
  ResponsibleNetsOptions ro = o.members;
  ro.seed = DeriveSeed(seed, 400 + bs);
  ro.threads = threads;
  Dataset sim;
  if (o.train_in_simulation) {
    std::vector<Pose2D> poses;
    Rng pose_rng(DeriveSeed(seed, 500 + bs));
    SampleFreePoses(map, free, o.simulated_poses, pose_rng, poses);
    WorldSpec sim_world = world;
    sim_world.laser.dropout_probability = o.dropout;
    sim = ScanPoses(sim_world, poses, true, DeriveSeed(seed, 600 + bs));
    sim.meta.laser.max_range = o.max_range;
  }
  const Dataset& train = o.train_in_simulation ? sim : rtrain;
  e.train_scans = train.size();
  const auto t_resp = std::chrono::steady_clock::now();
  e.members = TrainEnsemble(train, ro, o.ensemble, 0, 0, threads);
  e.training_s = SecondsSince(t_resp);
  // The sequence vote's ensemble: the members, or as many trained on the
  // same scans with sequence_regions regions (seeds derived apart).
  std::vector<ResponsibleNets> seq_trained;
  if (o.sequence_regions > 0 && o.sequence_regions != e.members[0].regions()) {
    const auto t_seq = std::chrono::steady_clock::now();
    seq_trained = TrainEnsemble(train, ro, o.ensemble, o.sequence_regions, 1000, threads);
    e.sequence_training_s = SecondsSince(t_seq);
  }
  const std::span<const ResponsibleNets> seq_members =
      seq_trained.empty() ? std::span<const ResponsibleNets>(e.members) : seq_trained;
  e.sequence_regions = seq_members[0].regions();
  for (const ResponsibleNets& m : e.members) {
    const PoseErrors me = EvaluateNets(m, rtest);
    e.member_median_m.push_back(Median(me.position_m));
    e.member_region_accuracy.push_back(me.region_accuracy);
    e.mean_region_accuracy += me.region_accuracy / static_cast<double>(e.members.size());
  }
  const size_t n = data.samples.size();
  e.ensemble_error_m.assign(n, kNaN);
  e.best_error_m.assign(n, kNaN);
  e.sequence_best_error_m.assign(n, kNaN);
  e.simulated_error_m.assign(n, kNaN);
  e.sequence_error_m.assign(n, kNaN);
  std::vector<bool> unseen(n, o.train_in_simulation);
  for (size_t i : split.test) unseen[i] = true;
  std::vector<Pose2D> ensemble_pose(n);
  for (size_t i = 0; i < n; ++i) {
    const Sample& smp = data.samples[i];
    ensemble_pose[i] = EstimateByEnsemble(e.members, smp.ranges).pose;
    if (!unseen[i]) continue;
    e.ensemble_error_m[i] = Distance(ensemble_pose[i], smp.pose);
    e.best_error_m[i] = BestAnswer(e.members, smp);
    e.sequence_best_error_m[i] =
        seq_trained.empty() ? e.best_error_m[i] : BestAnswer(seq_trained, smp);
  }
  {
    const RayCaster check_caster(map);
    CandidateCheck check;
    std::optional<RangeProfileNets> profile_nets;
    if (o.check == SequenceCheckKind::kNets) {
      const auto t_prof = std::chrono::steady_clock::now();
      RangeProfileNetsOptions po = o.profile;
      po.seed = DeriveSeed(seed, 2000 + bs);
      po.threads = threads;
      Rng prof_rng(DeriveSeed(seed, 2100 + bs));
      std::vector<Pose2D> poses;
      SampleFreePoses(map, free, o.profile_positions, prof_rng, poses);
      std::vector<Eigen::Vector2d> positions;
      for (const Pose2D& p : poses) positions.push_back(p.translation());
      profile_nets = TrainRangeProfilesInMap(map, positions, po, o.max_range, threads);
      e.profile_training_s = SecondsSince(t_prof);
      check = ProfileCheck(*profile_nets, data.meta.laser, o.check_tolerance_m, o.check_stride);
    } else if (o.check == SequenceCheckKind::kMap) {
      check =
          MapCheck(check_caster, data.meta.laser, o.check_tolerance_m, o.check_stride, o.max_range);
    }
    const std::vector<VoteScan> vote_scans = VoteScans(log, data, unseen, o.sequence_all_scans);
    std::optional<ScanMatcher> matcher;
    PoseRefiner refine;
    if (o.refine_on_map && o.check != SequenceCheckKind::kOff) {
      matcher.emplace(map, data.meta.laser);
      refine = [&matcher](const Pose2D& p, std::span<const float> r) {
        return matcher->Refine(p, r).pose;
      };
    }
    SequenceVote vote(seq_members, o.sequence, check, refine);
    std::vector<SequenceScan> seq_scans;
    for (const VoteScan& vs : vote_scans) seq_scans.push_back({vs.ranges, vs.time, vs.unseen});
    const SequenceVoteTrace trace = RunSequenceVote(vote, seq_scans);
    for (size_t v = 0; v < vote_scans.size(); ++v) {
      if (vote_scans[v].paired < 0 || !trace.answers[v]) continue;
      const size_t i = static_cast<size_t>(vote_scans[v].paired);
      e.sequence_error_m[i] = Distance(*trace.answers[v], data.samples[i].pose);
    }
    e.sequence_update_us = trace.update_us;
    e.sequence_time_reversals = trace.time_reversals;
  }
  const auto errors_at = [&](const std::vector<size_t>& indices) {
    PoseErrors pe;
    for (size_t i : indices) {
      const Pose2D& truth = data.samples[i].pose;
      pe.position_m.push_back(Distance(ensemble_pose[i], truth));
      pe.heading_deg.push_back(HeadingErrorDeg(ensemble_pose[i].theta, truth.theta));
    }
    return pe;
  };
  e.test = errors_at(split.test);
  e.test.region_accuracy = e.mean_region_accuracy;
  e.train = errors_at(split.train);
  e.stddev_xy_m = std::max(0.3, Median(e.train.position_m));
  e.stddev_theta_rad = DegToRad(std::max(5.0, Median(e.train.heading_deg)));
  if (o.train_in_simulation) {
    // Fresh simulated scans at the test poses and at every pose of the log,
    // with the laser of the networks' training: what they would reach if
    // the real scans looked like the simulated ones.
    std::vector<Pose2D> test_poses;
    for (const Sample& smp : rtest.samples) test_poses.push_back(smp.pose);
    WorldSpec test_world = world;
    test_world.laser.dropout_probability = o.dropout;
    const Dataset sim_test = ScanPoses(test_world, test_poses, true, DeriveSeed(seed, 450));
    for (const ResponsibleNets& m : e.members) {
      e.simulated_test_region_accuracy +=
          EvaluateNets(m, sim_test).region_accuracy / e.members.size();
    }
    std::vector<double> sim_test_err;
    for (const Sample& smp : sim_test.samples) {
      sim_test_err.push_back(Distance(EstimateByEnsemble(e.members, smp.ranges).pose, smp.pose));
    }
    e.simulated_test = Summarize(sim_test_err);
    std::vector<Pose2D> all_poses;
    for (const Sample& smp : data.samples) all_poses.push_back(smp.pose);
    const Dataset sim_all = ScanPoses(test_world, all_poses, true, DeriveSeed(seed, 451));
    for (size_t i = 0; i < n; ++i) {
      e.simulated_error_m[i] = Distance(
          EstimateByEnsemble(e.members, sim_all.samples[i].ranges).pose, data.samples[i].pose);
    }
  }
  return e;
}

std::vector<SegmentComparisonRow> CompareBySegment(const std::vector<double>& time_s,
                                                   const std::vector<double>& dr_err,
                                                   const MapFreeEvaluation& e, int segments,
                                                   int holdout_every, int holdout_offset) {
  const size_t n = dr_err.size();
  const auto median_or_none = [](const std::vector<double>& v) {
    return v.empty() ? std::nullopt : std::optional<double>(Median(v));
  };
  std::vector<SegmentComparisonRow> rows;
  for (int seg = 0; seg < segments; ++seg) {
    std::vector<double> d, a, best, sim, seq, seq_best;
    double t0 = kNaN, t1 = kNaN;
    for (size_t i = 0; i < n; ++i) {
      if (static_cast<int>(i * static_cast<size_t>(segments) / n) != seg) continue;
      if (std::isnan(t0)) t0 = time_s[i];
      t1 = time_s[i];
      if (std::isnan(e.ensemble_error_m[i])) continue;
      d.push_back(dr_err[i]);
      a.push_back(e.ensemble_error_m[i]);
      best.push_back(e.best_error_m[i]);
      if (!std::isnan(e.simulated_error_m[i])) sim.push_back(e.simulated_error_m[i]);
      if (!std::isnan(e.sequence_error_m[i])) seq.push_back(e.sequence_error_m[i]);
      if (!std::isnan(e.sequence_best_error_m[i])) seq_best.push_back(e.sequence_best_error_m[i]);
    }
    if (a.empty()) continue;
    SegmentComparisonRow row;
    row.segment = seg;
    row.t0_s = t0;
    row.t1_s = t1;
    row.held_out = seg % holdout_every == holdout_offset;
    row.scans = a.size();
    row.dead_reckoning_m = Median(d);
    row.ensemble_m = Median(a);
    row.best_m = Median(best);
    row.simulated_m = median_or_none(sim);
    row.sequence_m = median_or_none(seq);
    row.sequence_best_m = median_or_none(seq_best);
    row.ensemble_wins = row.ensemble_m < row.dead_reckoning_m;
    row.sequence_wins = row.sequence_m && *row.sequence_m < row.dead_reckoning_m;
    rows.push_back(row);
  }
  return rows;
}

LocalizerOptions LogLocalizerOptions(const MclOptions& mcl, int mcl_particles, int global_particles,
                                     int hybrid_particles, int hybrid_settle_updates,
                                     double hybrid_wake_ratio) {
  LocalizerOptions lo;
  lo.mcl = mcl;
  // The hybrid's filter keeps its own resampling interval and seed.
  lo.hybrid.mcl.motion = mcl.motion;
  lo.hybrid.mcl.sensor = mcl.sensor;
  lo.hybrid.mcl.min_particles = std::min(mcl.min_particles, hybrid_particles);
  lo.hybrid.mcl.update_min_d = mcl.update_min_d;
  lo.hybrid.mcl.update_min_a = mcl.update_min_a;
  lo.hybrid.mcl.kld_bin_xy = mcl.kld_bin_xy;
  lo.mcl.max_particles = mcl_particles;
  lo.mcl.global_particles = global_particles;
  lo.hybrid.mcl.max_particles = hybrid_particles;
  lo.hybrid.mcl.global_particles = global_particles;
  lo.hybrid.settle_updates = hybrid_settle_updates;
  lo.hybrid.wake_likelihood_ratio = hybrid_wake_ratio;
  return lo;
}

}  // namespace annloc
