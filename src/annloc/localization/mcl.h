#ifndef ANNLOC_LOCALIZATION_MCL_H_
#define ANNLOC_LOCALIZATION_MCL_H_

// Monte Carlo localization, AMCL-class: Thrun, Burgard & Fox, "Probabilistic
// Robotics" (2005), Table 8.2 (MCL) with the odometry motion model
// (Table 5.6), the likelihood-field or beam sensor model (chapter 6),
// low-variance resampling (Table 4.4), augmented-MCL recovery (Table 8.3)
// and KLD-sampling (Table 8.4; Fox, IJRR 2003). Defaults follow ROS 1 amcl
// (cfg/AMCL.cfg) except where a field says otherwise.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "annloc/common/random.h"
#include "annloc/localization/localizer.h"
#include "annloc/localization/particle_filter.h"
#include "annloc/localization/sensor_model.h"
#include "annloc/sensor/ray_caster.h"
#include "annloc/sim/motion_model.h"
#include "annloc/world/occupancy_grid.h"

namespace annloc {

struct MclOptions {
  // Motion noise of the filter, in the book's form (sim/motion_model.h).
  // Default: 4x the simulator's default variances (2x its standard
  // deviations), the usual margin of a filter over the true noise. Not
  // comparable with AMCL's odom_alpha1..4 (0.2 each), which scale unsquared
  // magnitudes.
  OdometryNoise motion{0.02, 0.004, 0.02, 0.004};
  // Laser model, beam subset, mixture weights (AMCL laser_* parameters).
  SensorModelOptions sensor;

  // Particle count bounds, 1 <= min_particles <= max_particles <= 10^7
  // (AMCL min_particles 100, max_particles 5000). Without KLD-sampling the
  // count stays at max_particles.
  int min_particles = 100;
  int max_particles = 5000;
  // Particles drawn by ResetGlobal() (>= min_particles; 0: max_particles,
  // as AMCL's global_localization service does).
  int global_particles = 0;

  // KLD-sampling (Fox 2003): on, with epsilon 'kld_err' (> 0) and the normal
  // quantile 'kld_z' used *as the z value itself* (AMCL semantics: its
  // default 0.99 corresponds to delta = 0.16; z = 2.326 gives delta = 0.01),
  // over bins of kld_bin_xy metres (> 0) and kld_bin_theta radians (> 0).
  // AMCL hard-codes 0.5 m x 0.5 m x 10 degrees.
  bool kld_sampling = true;
  double kld_err = 0.01;
  double kld_z = 0.99;
  double kld_bin_xy = 0.5;
  double kld_bin_theta = DegToRad(10.0);

  // Augmented MCL (Table 8.3): 0 <= alpha_slow < alpha_fast <= 1 enables
  // random particles with probability max(0, 1 - w_fast / w_slow); both 0
  // (the default, as in AMCL) disables it. AMCL suggests 0.001 / 0.1.
  // w is the per-beam geometric mean of the average scan likelihood, so the
  // ratio does not depend on the number of beams.
  double recovery_alpha_slow = 0.0;
  double recovery_alpha_fast = 0.0;

  // Filter updates happen after the robot has moved update_min_d metres
  // (>= 0) or turned update_min_a radians (>= 0) since the last one (AMCL:
  // 0.2 m, pi/6), on the first scan after a reset, and after ForceUpdate().
  double update_min_d = 0.2;
  double update_min_a = kPi / 6;
  // Resample every this many filter updates (>= 1; AMCL 2, nav2 1).
  int resample_interval = 2;

  // Estimate: the weighted mean of all particles; when their position
  // spread sqrt(var_x + var_y) exceeds cluster_spread_m (m, > 0) the
  // particles are clustered by connected KLD bins and the heaviest cluster is
  // used (AMCL always reports its heaviest cluster).
  double cluster_spread_m = 0.5;
  // confidence = cluster weight * 1 / (1 + var_xy / confidence_stddev_m^2)
  // (m, > 0).
  double confidence_stddev_m = 0.3;

  // Seed of the localizer's own Rng.
  uint64_t seed = 1;

  // Throws InputError naming the bad key ("mcl: 'max_particles' ...").
  void Validate() const;
};

// Internal counters, for experiments and tests.
struct MclStats {
  size_t particles = 0;
  // Occupied KLD bins after the last resampling.
  size_t bins = 0;
  // Per-beam average likelihood of the last sensor update (see
  // MclOptions::recovery_alpha_slow) and its slow and fast averages.
  double w_avg = 0.0;
  double w_slow = 0.0;
  double w_fast = 0.0;
  // Probability of a random particle at the last resampling.
  double random_fraction = 0.0;
  // Whether the last Update() ran the filter (false: below update_min_d/a).
  bool filter_updated = false;
  long filter_updates = 0;
};

// Keeps a reference to 'grid' (beam model): the grid must outlive it.
// Thread-compatible.
class MclLocalizer : public Localizer {
 public:
  MclLocalizer(const OccupancyGrid& grid, const LaserOptions& laser, const MclOptions& options);
  // Shares a precomputed likelihood field (e.g. between the localizers of
  // one experiment); its grid must be 'grid' (InputError otherwise).
  MclLocalizer(const OccupancyGrid& grid, const LaserOptions& laser, const MclOptions& options,
               std::shared_ptr<const DistanceMap> distance_map);

  std::string name() const override { return "mcl"; }
  void Reset(const Pose2D& initial, const Eigen::Matrix3d& cov) override;
  void ResetGlobal() override;
  PoseEstimate Update(const OdometryPair& odom, const LaserScan& scan) override;
  size_t RuntimeBytes() const override;

  // Runs the filter on the next scan even without motion (AMCL's
  // request_nomotion_update service).
  void ForceUpdate() { force_update_ = true; }

  const MclOptions& options() const { return options_; }
  const MclStats& stats() const { return stats_; }
  const std::vector<Pose2D>& particles() const { return poses_; }
  // Normalised weights of particles().
  const std::vector<double>& weights() const { return weights_; }
  const PoseEstimate& estimate() const { return estimate_; }

  // Visible for testing: the scan log-likelihood of one pose under the
  // configured sensor model (before the exponent).
  double ScanLogLikelihood(const Pose2D& pose, const LaserScan& scan);

 protected:
  // Called after the motion update and before the sensor update of every
  // filter update; the hybrid localizer injects proposals here.
  virtual void BeforeMeasurement(const LaserScan& /*scan*/) {}
  // A uniform pose over the free cells (Rng draws: cell, x, y, theta).
  Pose2D RandomFreePose();
  // Replaces the particle set by 'n' draws from N(mean, cov).
  void DrawGaussian(const Pose2D& mean, const Eigen::Matrix3d& cov, size_t n, Pose2D* out);

  Rng rng_;
  MclOptions options_;
  LaserOptions laser_;
  std::vector<Pose2D> poses_;
  std::vector<double> weights_;  // normalised
  PoseEstimate estimate_;
  // The last estimate moved by the odometry since (valid in
  // BeforeMeasurement).
  Pose2D predicted_pose_;
  MclStats stats_;

 private:
  void Init(const OccupancyGrid& grid);
  void MotionUpdate(const OdometryDelta& delta);
  void SensorUpdate(const LaserScan& scan);
  void ComputeEstimate();
  void Resample();

  std::optional<LikelihoodField> field_;
  std::optional<RayCaster> caster_;
  std::vector<int> beam_subset_;
  PreparedScan prepared_;
  std::vector<uint32_t> free_cells_;
  int grid_width_ = 0;
  double grid_resolution_ = 0.0;
  Pose2D grid_origin_;
  PoseBinSet bins_;

  bool initialized_ = false;
  bool force_update_ = false;
  int updates_since_resample_ = 0;
  // Accumulated odometry (a virtual odometry frame) and its value at the
  // last filter update.
  Pose2D odom_;
  Pose2D odom_at_update_;
  Pose2D estimate_at_update_;
  double w_slow_ = 0.0;
  double w_fast_ = 0.0;

  // Scratch, sized once.
  std::vector<float> gx_, gy_, gc_, gs_;
  std::vector<float> beam_scratch_;
  std::vector<double> loglik_;
  std::vector<uint32_t> indices_;
  std::vector<Pose2D> new_poses_;
  std::vector<double> scratch_weights_;
};

}  // namespace annloc

#endif  // ANNLOC_LOCALIZATION_MCL_H_
