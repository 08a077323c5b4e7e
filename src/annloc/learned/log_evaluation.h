#ifndef ANNLOC_LEARNED_LOG_EVALUATION_H_
#define ANNLOC_LEARNED_LOG_EVALUATION_H_

// Held-out evaluation of the learned localizers on a log with reference
// poses (a SLAM-corrected log, optionally with the robot's raw odometry):
// the trajectory-segment split, scan networks scored on held-out scans, and
// the map-free localizers (an ensemble of responsible networks and the
// sequence vote with its range-profile check) trained in the log's map and
// scored at every scan they never trained on.
//
//   SegmentSplitResult split = SegmentSplit(data.size(), 10, 5, 2);
//   MapFreeEvaluation e = EvaluateMapFree(log, data, split, world, free, opt, seed, 0, 2);
//   // e.ensemble_error_m[i]: the ensemble's error at scan i (NaN if trained on)

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "annloc/geometry/pose2d.h"
#include "annloc/learned/known_pose_mapper.h"
#include "annloc/learned/metrics.h"
#include "annloc/learned/range_profile_nets.h"
#include "annloc/learned/responsible_nets.h"
#include "annloc/learned/scan_net.h"
#include "annloc/learned/sequence_vote.h"
#include "annloc/localization/factory.h"
#include "annloc/localization/mcl.h"
#include "annloc/sensor/laser.h"
#include "annloc/sim/dataset.h"
#include "annloc/sim/world_spec.h"
#include "annloc/world/occupancy_grid.h"

namespace annloc {

// Splits 0..n-1 into 'segments' contiguous, near-equal blocks of the
// trajectory and puts the blocks with index % every == offset into 'test'
// (whole segments, never single neighbouring scans), the others into
// 'train'. REQUIRES 1 <= segments <= n, every >= 2, 0 <= offset < every.
struct SegmentSplitResult {
  std::vector<size_t> train, test;
};
SegmentSplitResult SegmentSplit(size_t n, int segments, int every, int offset);

// A log of scans at reference poses and, when the robot's own odometry is
// known, its raw scans.
struct ReferenceLog {
  std::string name;
  std::vector<PosedScan> scans;  // at the reference poses
  std::vector<double> times;     // s, the logger time of each scan
  // Per scan of 'scans' (same order; empty without raw odometry): the raw
  // odometry pose and the raw scan.
  std::vector<Pose2D> raw_odometry;
  std::vector<LaserScan> raw_scans;
  // Every raw scan from the first to the last paired one, with its raw
  // odometry, logger time (s) and, for the paired scans only, the reference
  // pose.
  std::vector<LaserScan> all_raw_scans;
  std::vector<Pose2D> all_raw_odometry;
  std::vector<double> all_raw_times;
  std::vector<std::optional<Pose2D>> all_raw_truth;
  int all_raw_first = 0;  // the raw log's index of all_raw_scans[0]
  std::string raw_name;   // the raw log's name (for messages)
};

// 'scan' with max_range lowered to 'max_range' (m): readings at or beyond
// it become no returns (== max_range).
LaserScan ClipScan(const LaserScan& scan, double max_range);

// Fraction of the readings of 'scans' at or beyond their max_range, [0, 1].
double NoReturnFraction(const std::vector<PosedScan>& scans);

// The log's scans at their reference poses as a dataset of 'laser' over
// the extent of 'grid'.
Dataset ReferenceDataset(const ReferenceLog& log, const LaserOptions& laser,
                         const OccupancyGrid& grid);

// Dead reckoning from the first reference pose along the raw odometry, per
// scan. REQUIRES log.raw_odometry (one per scan).
std::vector<Pose2D> DeadReckoningPoses(const ReferenceLog& log);

// Scan-network answers and errors at data.samples[idx] (position in m,
// heading in degrees; NaN where an output is missing).
struct ScanNetErrors {
  std::vector<double> position_m, heading_deg;
  std::vector<Pose2D> estimates;
};
ScanNetErrors EvaluateScanNet(const nn::Network& net, const ScanNetCodec& codec,
                              const Dataset& data, const std::vector<size_t>& idx);

// Each of 'poses', 'repeats' times (>= 1): as given the first time, then
// moved by a uniform jitter of +-jitter_m (m) per axis. Appended to 'out'.
void JitteredPoses(const std::vector<Pose2D>& poses, int repeats, double jitter_m, Rng& rng,
                   std::vector<Pose2D>& out);

// Errors of single-scan estimates (no prediction) on a dataset.
struct PoseErrors {
  std::vector<double> position_m, heading_deg;
  double region_accuracy = 1.0;  // classifier argmax == nearest region of the truth
  // The truth's region is among the classifier's 4 most probable.
  double region_top4_recall = 1.0;
  // Per scan, the least position error among Hypotheses(scan, 4, 0): what
  // a filter that weighs 4 candidates (the hybrid) can find.
  std::vector<double> best_of4_position_m;
};
PoseErrors EvaluateNets(const ResponsibleNets& nets, const Dataset& test);

// What the sequence vote checks its candidates with (SequenceVote's
// CandidateCheck).
enum class SequenceCheckKind {
  kOff,   // no check
  kNets,  // range-profile networks trained on ray casts in the map
  kMap,   // the map's own ray casts: the bound of what a check can tell
};

struct MapFreeOptions {
  // Train on scans simulated at free poses of the map (true) or on the
  // log's training scans (false).
  bool train_in_simulation = true;
  // Simulated training poses, uniform over the free cells, [1, 1e7].
  int simulated_poses = 30000;
  // Probability of a random no-return per simulated beam, [0, 1]. 0: real
  // no-returns are far or glass-facing beams, not random ones.
  double dropout = 0.0;
  // Range the networks read (m, > 0): farther readings are no returns.
  double max_range = 20.0;
  // The ensemble's members (EstimateByEnsemble), [1, 16].
  int ensemble = 3;
  ResponsibleNetsOptions members;
  // The sequence vote and its own ensemble's regions (0: it votes among
  // the members above), [0, 1024].
  SequenceVoteOptions sequence;
  int sequence_regions = 128;
  // With raw scans: the vote reads every raw scan and is scored at the
  // paired ones (a raw scan is unseen when the next paired one is).
  bool sequence_all_scans = true;
  SequenceCheckKind check = SequenceCheckKind::kNets;
  // The check: returns within tolerance_m (m, > 0) of the predicted range,
  // every stride-th beam (>= 1).
  double check_tolerance_m = 0.3;
  int check_stride = 4;
  // Range-profile networks (kNets): trained at this many free positions.
  RangeProfileNetsOptions profile;
  int profile_positions = 100000;
  // Each answer of the vote refined by scan matching against the map
  // (ScanMatcher, the vote's PoseRefiner), as SequenceLocalizer does when
  // given its map; false, or with check kOff (the networks' own answers,
  // bounded by sequence_best_error_m): the vote's answers as they are.
  bool refine_on_map = true;
};

// The map-free localizers on one log, with per-scan errors (m) against the
// reference poses, NaN where not evaluated (a scan they trained on).
struct MapFreeEvaluation {
  std::vector<ResponsibleNets> members;
  int sequence_regions = 0;  // regions of the sequence vote's ensemble
  size_t train_scans = 0;
  std::vector<double> ensemble_error_m;       // EstimateByEnsemble
  std::vector<double> best_error_m;           // least error of any member's region network
  std::vector<double> simulated_error_m;      // the ensemble on scans simulated at the poses
  std::vector<double> sequence_error_m;       // the sequence vote
  std::vector<double> sequence_best_error_m;  // least error of its ensemble's answers
  PoseErrors test, train;                     // the ensemble on the test / training scans
  std::vector<double> member_median_m, member_region_accuracy;  // on the test scans
  double mean_region_accuracy = 0.0;
  // Simulated scans at the test poses (train_in_simulation only).
  std::optional<ErrorStats> simulated_test;
  double simulated_test_region_accuracy = 0.0;
  std::vector<double> sequence_update_us;  // wall time of each vote update (us)
  int sequence_time_reversals = 0;
  double training_s = 0.0, sequence_training_s = 0.0, profile_training_s = 0.0;
  // Measurement noise for a localizer reading the ensemble: the median
  // training errors, at least 0.3 m and 5 degrees (rad).
  double stddev_xy_m = 0.0, stddev_theta_rad = 0.0;
};

// Trains and scores the map-free localizers on 'log' (its scans as 'data',
// split by 'split'), simulating in 'world' (the log's map) at poses drawn
// over 'free' (FreeCells of the map). Seeds derive from 'seed' and
// 'log_index' (a log gets the same numbers whatever else runs). Throws
// InputError for a raw scan whose beam count differs from the paired ones.
MapFreeEvaluation EvaluateMapFree(const ReferenceLog& log, const Dataset& data,
                                  const SegmentSplitResult& split, const WorldSpec& world,
                                  std::span<const CellIndex> free, const MapFreeOptions& options,
                                  uint64_t seed, uint64_t log_index, int threads);

// One segment of a segment-by-segment comparison against dead reckoning
// (median position errors in m at the scans the networks never trained on;
// nullopt where a series has no value in the segment).
struct SegmentComparisonRow {
  int segment = 0;
  double t0_s = 0.0, t1_s = 0.0;  // time span since the first scan (s)
  bool held_out = false;
  size_t scans = 0;
  double dead_reckoning_m = 0.0, ensemble_m = 0.0, best_m = 0.0;
  std::optional<double> simulated_m, sequence_m, sequence_best_m;
  bool ensemble_wins = false, sequence_wins = false;  // below dead reckoning's median
};
// Per segment of SegmentSplit(n, segments, ...) with an evaluated scan.
std::vector<SegmentComparisonRow> CompareBySegment(const std::vector<double>& time_s,
                                                   const std::vector<double>& dead_reckoning_m,
                                                   const MapFreeEvaluation& e, int segments,
                                                   int holdout_every, int holdout_offset);

// The localizers' options on a real log: 'mcl' for MCL with 'mcl_particles'
// (tracking) and 'global_particles' (global start); the hybrid's filter
// takes its motion and sensor models, gates and bins, with at most
// 'hybrid_particles', and settles and wakes as HybridOptions describe.
LocalizerOptions LogLocalizerOptions(const MclOptions& mcl, int mcl_particles, int global_particles,
                                     int hybrid_particles, int hybrid_settle_updates,
                                     double hybrid_wake_ratio);

}  // namespace annloc

#endif  // ANNLOC_LEARNED_LOG_EVALUATION_H_
