#ifndef ANNLOC_LOCALIZATION_SENSOR_MODEL_H_
#define ANNLOC_LOCALIZATION_SENSOR_MODEL_H_

// Laser measurement models p(z | x, m) of Thrun, Burgard & Fox,
// "Probabilistic Robotics" (2005), chapter 6:
//  - the likelihood field (section 6.4, Table 6.3) on a precomputed
//    DistanceMap, turned into a per-cell table of log-likelihoods so that a
//    beam costs one multiply-add and one load;
//  - the beam model (section 6.3, Table 6.1, eqs. 6.4-6.10), which ray casts
//    the expected range z* for every beam and particle.
// Both use an evenly spaced subset of the beams (AMCL's laser_max_beams) and
// combine beams by the product of Thrun's tables (a sum of logs here),
// optionally tempered by 'exponent'.

#include <cstddef>
#include <memory>
#include <vector>

#include "annloc/geometry/pose2d.h"
#include "annloc/sensor/laser.h"
#include "annloc/sensor/ray_caster.h"
#include "annloc/world/distance_map.h"
#include "annloc/world/occupancy_grid.h"

namespace annloc {

enum class SensorModelType { kLikelihoodField, kBeam };

// Defaults are ROS 1 amcl's (cfg/AMCL.cfg); nav2_amcl uses z_hit 0.5,
// z_rand 0.5 and 60 beams.
struct SensorModelOptions {
  SensorModelType type = SensorModelType::kLikelihoodField;
  // Beams used per update, evenly spaced over the scan, [1, 100000]
  // (AMCL laser_max_beams: 30; nav2 max_beams: 60).
  int max_beams = 30;
  // Mixture weights (>= 0, z_hit > 0). The likelihood field uses z_hit and
  // z_rand; the beam model all four. They are used as given, as in AMCL
  // (Thrun requires the beam model's four to sum to 1).
  double z_hit = 0.95;
  double z_short = 0.1;
  double z_max = 0.05;
  double z_rand = 0.05;
  // Standard deviation of the hit Gaussian (m, > 0).
  double sigma_hit = 0.2;
  // Rate of the exponential "short" component (1/m, > 0).
  double lambda_short = 0.1;
  // Likelihood field: distances to obstacles are capped here (m, > 0;
  // AMCL laser_likelihood_max_dist 2.0).
  double max_distance = 2.0;
  // Likelihood field: the unknown region is a solid obstacle, as it stops
  // the simulator's rays (RayCasterOptions::unknown_is_occupied, true): its
  // surface scores as a wall and a point inside it by its depth (see
  // DistanceMap). The model then sees the walls the simulated laser sees,
  // e.g. the unknown outside of a ROS map whose outline is not drawn as
  // walls. false is
  // AMCL's field (occupied cells only), right for maps whose unknown cells
  // were merely never observed.
  bool unknown_is_occupied = true;
  // Likelihood field: AMCL's beam skipping (likelihood_field_prob, do_beamskip),
  // which drops the beams that fit the map at too few particles: readings on
  // people or moved furniture, which the map does not show, the role of
  // Thrun's z_short (section 6.3) in a model without expected ranges. A beam
  // "fits" a particle when its endpoint lies within beam_skip_distance (m,
  // > 0) of an obstacle; it is used when it fits at least beam_skip_threshold
  // of the particles ([0, 1]); when more than beam_skip_error_threshold of
  // the beams ((0, 1]) would be dropped, the filter is lost and all are used.
  // Off by default, as in AMCL: it sharpens tracking among people but slows
  // global convergence and recovery from a kidnapping, where a spread
  // particle set makes the right beams look like misfits.
  bool beam_skip = false;
  double beam_skip_distance = 0.5;
  double beam_skip_threshold = 0.3;
  double beam_skip_error_threshold = 0.9;
  // The scan likelihood is raised to this power, (0, 1]: 1 is the book's
  // product of independent beams; smaller values flatten the posterior to
  // allow for correlated beams and map discretisation (not in AMCL).
  double exponent = 1.0;

  // Throws InputError naming the bad key ("sensor model: 'sigma_hit' ...").
  void Validate() const;
};

// Indices of 'max_beams' evenly spaced beams of a 'beams'-beam scan:
// floor(j * beams / m) for j < m = min(beams, max_beams). (AMCL steps by
// (beams - 1) / (max_beams - 1) in integer arithmetic instead, which can use
// more beams than asked for.)
std::vector<int> EvenBeamSubset(int beams, int max_beams);

// Likelihood-field probability of one beam whose endpoint lies 'dist' metres
// from the nearest obstacle (Table 6.3): z_hit * N(dist; 0, sigma_hit^2) +
// z_rand / max_range. (AMCL leaves out the Gaussian's 1/(sqrt(2 pi) sigma).)
double LikelihoodFieldBeamProbability(double dist, const SensorModelOptions& o, double max_range);

// Beam-model probability p(z | z*) of one reading (Table 6.1, eqs. 6.4-6.10):
// z_hit * p_hit + z_short * p_short + z_max * p_max + z_rand * p_rand, with
// p_hit the Gaussian N(z; z*, sigma_hit^2) normalised over [0, max_range],
// p_short = lambda e^(-lambda z) / (1 - e^(-lambda z*)) on [0, z*], p_max = 1
// at z >= max_range, p_rand = 1 / max_range on [0, max_range).
double BeamModelProbability(double z, double z_star, const SensorModelOptions& o, double max_range);

// The beams of one scan that a model uses, in the robot frame. Buffers are
// reused between updates (no allocation once sized).
struct PreparedScan {
  // Endpoints (m, robot frame, mount applied) of the used beams that have a
  // return (range < max_range): the likelihood field's input.
  std::vector<float> end_x, end_y;
  // Every used beam: range (m) and direction (rad, robot frame); the beam
  // model's input.
  std::vector<float> range, angle;
  // Sensor pose in the robot frame.
  Pose2D mount;
  double max_range = 0.0;
  // Number of beams used (the subset size).
  int used_beams = 0;
};
void PrepareScan(const LaserScan& scan, const LaserOptions& laser, const std::vector<int>& subset,
                 PreparedScan* out);

// Thrun's likelihood field precomputed as log(z_hit N(d) + z_rand / z_max)
// for every cell of the grid. Keeps a shared_ptr to its DistanceMap so that
// several models can share one.
class LikelihoodField {
 public:
  // Builds its own DistanceMap (unknown cells are obstacles unless
  // options.unknown_is_occupied is false, AMCL's field).
  LikelihoodField(const OccupancyGrid& grid, const SensorModelOptions& options, double max_range);
  // Uses a precomputed 'distance_map', which must have the grid's size and
  // resolution and options.max_distance as its cap (InputError otherwise).
  LikelihoodField(const OccupancyGrid& grid, std::shared_ptr<const DistanceMap> distance_map,
                  const SensorModelOptions& options, double max_range);

  // Sum over the prepared endpoints of log p (not yet tempered) for the
  // robot at 'pose' (map frame). Endpoints outside the grid count as at
  // max_distance from any obstacle.
  double ScanLogLikelihood(const Pose2D& pose, const PreparedScan& scan) const;
  // Same for 'n' poses given as float arrays in the *grid* frame (see
  // ToGridFrame), written to 'out'. The hot loop of MCL.
  void ScanLogLikelihoodGrid(const float* gx, const float* gy, const float* gc, const float* gs,
                             size_t n, const PreparedScan& scan, double* out) const;
  // As ScanLogLikelihoodGrid with AMCL's beam skipping (see
  // SensorModelOptions::beam_skip): the sum runs over the beams that fit at
  // least beam_skip_threshold of the n poses. 'scratch' is reused between
  // calls.
  void ScanLogLikelihoodGridBeamSkip(const float* gx, const float* gy, const float* gc,
                                     const float* gs, size_t n, const PreparedScan& scan,
                                     std::vector<float>* scratch, double* out) const;
  // log p of one endpoint at map point 'p'.
  double PointLogLikelihood(const Eigen::Vector2d& p) const;
  // Same for a point given in the grid frame (m).
  float GridPointLogLikelihood(float gx, float gy) const {
    const float fx = gx * inv_resolution_, fy = gy * inv_resolution_;
    if (fx >= 0.0f && fy >= 0.0f && fx < static_cast<float>(width_) &&
        fy < static_cast<float>(height_)) {
      return table_[static_cast<size_t>(fy) * width_ + static_cast<size_t>(fx)];
    }
    return log_off_map_;
  }

  // Map frame -> grid frame (axes along the cells, origin at the corner of
  // cell (0, 0)).
  Pose2D ToGridFrame(const Pose2D& map_pose) const { return origin_inv_ * map_pose; }

  const DistanceMap& distance_map() const { return *distance_map_; }
  const std::shared_ptr<const DistanceMap>& shared_distance_map() const { return distance_map_; }
  double log_off_map() const { return log_off_map_; }
  size_t ByteSize() const { return distance_map_->ByteSize() + table_.size() * sizeof(float); }

 private:
  void Build(const OccupancyGrid& grid, double max_range);

  std::shared_ptr<const DistanceMap> distance_map_;
  SensorModelOptions options_;
  Pose2D origin_inv_;
  int width_ = 0;
  int height_ = 0;
  float inv_resolution_ = 1.0f;
  float log_off_map_ = 0.0f;
  // log p at beam_skip_distance: an endpoint scoring above it fits.
  float log_fits_ = 0.0f;
  std::vector<float> table_;
};

// Beam-model scan log-likelihood for the robot at 'pose' (map frame): one
// ray cast per used beam.
double BeamModelScanLogLikelihood(const RayCaster& caster, const Pose2D& pose,
                                  const PreparedScan& scan, const SensorModelOptions& options);

}  // namespace annloc

#endif  // ANNLOC_LOCALIZATION_SENSOR_MODEL_H_
