#ifndef ANNLOC_LEARNED_LOCALIZATION_MODEL_H_
#define ANNLOC_LEARNED_LOCALIZATION_MODEL_H_

// The learned localizer of one building as one value: what a robot carries
// to localize there. It holds the laser it was trained for, the identity of
// the map it was trained on, and the networks:
//  - 'members': an ensemble of responsible networks (responsible_nets.h;
//    members trained with different seeds, so on different region splits),
//    read scan by scan by the `ann`, `ekf` and `hybrid` methods
//    (EstimateByEnsemble / EnsembleHypotheses);
//  - 'sequence_members': a finer ensemble the sequence vote chooses among
//    (sequence_vote.h);
//  - 'profile': range-profile networks (range_profile_nets.h), the vote's
//    check of a candidate pose against the scan.
// Everything is trained on scans simulated in the map (TrainModel), so a map
// and a laser geometry are all a new building needs. io/model_io.h reads
// and writes it as a directory (docs/model-format.md).
//
//   ModelTrainingOptions opt;          // the product's defaults
//   LocalizationModel m = TrainModel(grid, laser, opt);
//   SequenceLocalizer loc(m);          // a Localizer without odometry or map

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "annloc/geometry/pose2d.h"
#include "annloc/learned/occlusion_augment.h"
#include "annloc/learned/range_profile_nets.h"
#include "annloc/learned/responsible_nets.h"
#include "annloc/learned/sequence_vote.h"
#include "annloc/localization/factory.h"
#include "annloc/localization/localizer.h"
#include "annloc/localization/scan_matcher.h"
#include "annloc/sensor/laser.h"
#include "annloc/world/occupancy_grid.h"

namespace annloc {

// What identifies a map: a content hash and its frame.
struct MapIdentity {
  // "fnv1a64:<16 hex digits>": FNV-1a (64 bit) over, as 64-bit little-endian
  // integers, the width, height, resolution (nm) and origin x, y (um) and
  // theta (urad), then the trinary state (one byte, CellState) of every cell
  // in row-major order from the origin cell.
  std::string hash;
  double resolution = 0.0;  // m per cell
  Pose2D origin;            // pose of cell (0, 0)'s corner in the map frame
  int width = 0, height = 0;
};
MapIdentity IdentifyMap(const OccupancyGrid& grid);

// The scan encoding a laser allows: kAlignedFourier for a full circle of
// evenly spaced beams (2 pi / beams apart), kWallAligned otherwise.
ScanFeatures EncodingForLaser(const LaserOptions& laser);

// A laser geometry by name: "sick-lms-1deg" (180 deg, 181 beams, 1 deg),
// "sick-lms-0.5deg" (180 deg, 361 beams), "hokuyo-utm30lx" (270 deg, 1081
// beams at 0.25 deg, 30 m), "scan360" (360 deg, 360 beams at 1 deg, 8 m);
// SICKs reach 80 m on paper, 50 m is used. Mount at the robot centre.
// Throws InputError listing the names.
LaserOptions ModelLaserPreset(const std::string& name);
std::vector<std::string> ModelLaserPresetNames();

// Training of a model (TrainModel). Defaults are the product's.
struct ModelTrainingOptions {
  // Simulated training scans of the responsible networks, at poses drawn
  // uniformly over the free cells at least 'clearance_m' from an occupied or
  // unknown cell, uniform headings; [100, 10^7].
  int poses = 30000;
  double clearance_m = 0.3;           // m, [0, 5]
  double noise_stddev_m = 0.03;       // Gaussian range noise of those scans (m, [0, 1])
  double network_max_range_m = 20.0;  // farther readings are no returns (m, (0, 200])
  // People and robots the map does not show, simulated in a share of those
  // scans (AugmentOcclusions); probability 0 turns it off.
  OcclusionAugmentOptions occlusion;
  // Members of each ensemble, [1, 16].
  int members = 3;
  // Regions of the per-scan ensemble's members, [1, 256] (360-degree
  // lasers: 0, one per 2.5 m^2 of free area).
  int regions = 8;
  // Regions of the sequence vote's members, [1, 256]; equal to 'regions':
  // the vote reads the per-scan ensemble.
  int sequence_regions = 128;
  // Ray-cast training positions of the range-profile networks, [100, 10^7],
  // and their options.
  int profile_positions = 100000;
  RangeProfileNetsOptions profile;
  // Scale of training (epochs, hidden widths, sizes); quick is for tests.
  bool quick = false;
  uint64_t seed = 1;
  int threads = 1;  // [1, 256]; the result does not depend on it

  // A much smaller training for tests and smoke runs.
  static ModelTrainingOptions Quick();
  void Validate() const;  // InputError naming the field
};

// Where a model came from.
struct ModelProvenance {
  uint64_t seed = 0;
  int poses = 0;              // responsible-network training scans
  int profile_positions = 0;  // range-profile training positions
  int validation_poses = 0;   // held-out simulated scans of the noise estimate
  double wall_time_s = 0.0;   // training wall time
  int threads = 1;
  std::string annloc_version;
  std::string source;  // what it was trained from (world, map or log path)
};

struct LocalizationModel {
  LaserOptions laser;  // geometry it reads (beams, fov, mount.theta, max range)
  MapIdentity map;
  ScanFeatures encoding = ScanFeatures::kWallAligned;
  std::vector<ResponsibleNets> members;
  std::vector<ResponsibleNets> sequence_members;  // empty: 'members'
  std::optional<RangeProfileNets> profile;
  // The vote's settings and the check's tolerance (m) and beam stride.
  SequenceVoteOptions sequence;
  double check_tolerance_m = 0.3;
  int check_stride = 4;
  // Measurement noise of the per-scan ensemble for the EKF / hybrid (m,
  // rad): median errors on held-out simulated scans, floored.
  double stddev_xy_m = 0.3;
  double stddev_theta_rad = 0.1;
  ModelProvenance provenance;

  std::span<const ResponsibleNets> VoteMembers() const {
    return sequence_members.empty() ? std::span<const ResponsibleNets>(members)
                                    : std::span<const ResponsibleNets>(sequence_members);
  }
  // Weight bytes of every network.
  size_t ByteSize() const;
  // The candidate check of the vote (empty without 'profile').
  CandidateCheck Check() const;
};

// The vote's defaults in a model: the real-data experiment's (a jump cost
// of 1.5 per metre for scans about 0.2 s apart, the check at weight 20,
// 48 refinement checks, 8 carried candidates).
SequenceVoteOptions ModelSequenceDefaults();

// The responsible networks' options of a model's members (before seeds):
// WallAlignedNets (responsible_nets.h) with EncodingForLaser's features
// (the aligned DFT, 8 terms, for a 360-degree laser), so each network file
// reads the features as they are.
ResponsibleNetsOptions ModelMemberOptions(const LaserOptions& laser, bool quick, int regions);

// Trains a model for 'laser' on scans simulated in 'grid' (see
// ModelTrainingOptions). Progress on a terminal (stderr). Throws InputError
// when the map has no free cell with the clearance, or for bad options.
// Deterministic for given inputs and options.seed, whatever options.threads.
LocalizationModel TrainModel(const OccupancyGrid& grid, const LaserOptions& laser,
                             const ModelTrainingOptions& options, const std::string& source);

// The localizer options of the product's map-based methods for a model's
// laser (MCL after AMCL, tuned for real logs: 5000 particles, at least 2000,
// 60 beams, odometry alphas 0.2, resampling every update; hybrid 2000
// particles, settling after 20 sure updates, up to 30 candidates).
LocalizerOptions ProductLocalizerOptions();

// Where the product's hybrid draws its proposals: the per_member best
// regions of each of the model's fine members (VoteMembers()), each answer
// a Gaussian candidate with these standard deviations. A fine member's
// answer is accurate in its own region but its region is often wrong at a
// look-alike place; many accurate candidates, weighed by the scans, find
// the robot where one coarse ensemble answer (whose median error can be a
// large part of the map) only spreads proposals over it.
struct ProductCandidates {
  int per_member = 8;             // regions per member, [1, 256]
  double stddev_xy_m = 0.5;       // m, > 0
  double stddev_theta_rad = 0.2;  // rad, > 0
};
ProductCandidates ProductCandidateOptions();

// The sequence vote as a Localizer: no odometry; every Update is the vote's
// answer for the scan. Given the model's map (which must outlive it), each
// answer is refined by scan matching against it (ScanMatcher with its
// default options, the vote's PoseRefiner); without one, no map is used.
// SetTime (s) before each Update gives the time between scans (without it,
// 0.2 s). The model must outlive it.
class SequenceLocalizer : public Localizer {
 public:
  explicit SequenceLocalizer(const LocalizationModel& model, const OccupancyGrid* map = nullptr);
  SequenceLocalizer(const SequenceLocalizer&) = delete;  // the vote refers to its matcher
  SequenceLocalizer& operator=(const SequenceLocalizer&) = delete;
  std::string name() const override { return "sequence"; }
  void Reset(const Pose2D& /*initial*/, const Eigen::Matrix3d& /*cov*/) override { vote_.Reset(); }
  void ResetGlobal() override { vote_.Reset(); }
  PoseEstimate Update(const OdometryPair& odom, const LaserScan& scan) override;
  size_t RuntimeBytes() const override { return model_.ByteSize(); }
  void SetTime(double t_s) { time_ = t_s; }

 private:
  const LocalizationModel& model_;
  std::optional<ScanMatcher> matcher_;
  SequenceVote vote_;
  std::optional<double> time_, last_time_;
};

// Throws InputError unless 'laser' has the model's beam geometry (beams,
// field of view, first-beam angle and step within 1e-4 rad): "<who>: the
// model '<name>' reads <geometry>, <what> has <geometry>".
void CheckModelLaser(const LocalizationModel& model, const LaserOptions& laser,
                     const std::string& model_name, const std::string& what);
// "181 beams, 180.0 deg field of view, first beam -90.00 deg, step 1.000 deg".
std::string DescribeLaserGeometry(const LaserOptions& laser);

}  // namespace annloc

#endif  // ANNLOC_LEARNED_LOCALIZATION_MODEL_H_
