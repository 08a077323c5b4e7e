#ifndef ANNLOC_LOCALIZATION_MARKOV_H_
#define ANNLOC_LOCALIZATION_MARKOV_H_

// Grid (histogram) Markov localization: Thrun, Burgard & Fox, "Probabilistic
// Robotics" (2005), section 8.2, Table 8.1 (grid_localization) with the
// odometry motion model (section 5.4) and the likelihood-field sensor model
// (section 6.4). The belief is a histogram over (x, y, theta) cells.
//
// Prediction (line 3 of Table 8.1) is done as the book suggests for speed
// (section 8.2.4, "shift + convolve"): every theta slice is shifted by the
// odometry translation along its own heading (bilinear, mass-preserving),
// rotated by rot1 + rot2 (linear between the two nearest slices) and then
// blurred by a separable Gaussian in x, y and theta whose standard deviations
// come from the motion model's variances (the x/y blur is isotropic with the
// larger of the along-track and cross-track deviations, a conservative
// approximation of the true, elongated noise).
//
// Correction (line 4): the scan log-likelihood of every free cell and
// heading, with the beam endpoints rotated once per heading slice.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "annloc/localization/localizer.h"
#include "annloc/localization/sensor_model.h"
#include "annloc/sim/motion_model.h"
#include "annloc/world/occupancy_grid.h"

namespace annloc {

struct MarkovOptions {
  // Motion noise assumed by the filter (book form; as MclOptions::motion).
  OdometryNoise motion{0.02, 0.004, 0.02, 0.004};
  // Likelihood field on a subset of beams. The defaults differ from AMCL's:
  // a wider hit Gaussian and a tempered product, because a cell's centre is
  // up to half a cell and half a heading bin away from the true pose.
  SensorModelOptions sensor = [] {
    SensorModelOptions s;
    s.max_beams = 30;
    s.sigma_hit = 0.3;
    s.exponent = 0.5;
    return s;
  }();
  // Histogram cell size (m, >= the map's resolution) and the number of
  // heading bins ([4, 3600]; 72 = 5 degrees).
  double xy_resolution = 0.2;
  int angle_bins = 72;
  // Extra blur added to every prediction (m and rad, >= 0): a floor for
  // the motion noise.
  double min_sigma_xy = 0.0;
  double min_sigma_theta = 0.0;
  // Filter updates after this much motion (as MclOptions).
  double update_min_d = 0.2;
  double update_min_a = kPi / 6;
  // After each correction every free cell gets at least this fraction of
  // the uniform probability, [0, 1): a small floor lets the filter recover
  // from a kidnapping. 0 = the book's filter.
  double uniform_floor = 0.0;
  // The estimate is the mean of the cells within estimate_window_m (m, > 0)
  // and estimate_window_theta (rad, > 0) of the most probable cell;
  // confidence = the probability mass in that window.
  double estimate_window_m = 0.6;
  double estimate_window_theta = DegToRad(20.0);

  // Throws InputError naming the bad key ("markov: 'xy_resolution' ...").
  void Validate() const;
};

// Keeps no reference to the grid. Thread-compatible.
class MarkovLocalizer : public Localizer {
 public:
  MarkovLocalizer(const OccupancyGrid& grid, const LaserOptions& laser,
                  const MarkovOptions& options,
                  std::shared_ptr<const DistanceMap> distance_map = nullptr);

  std::string name() const override { return "markov"; }
  void Reset(const Pose2D& initial, const Eigen::Matrix3d& cov) override;
  void ResetGlobal() override;
  PoseEstimate Update(const OdometryPair& odom, const LaserScan& scan) override;
  size_t RuntimeBytes() const override;

  // Histogram geometry.
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int ntheta() const { return nt_; }
  // Probability of cell (i, j, k); sums to 1 over all cells.
  double Probability(int i, int j, int k) const { return belief_[Index(i, j, k)]; }
  // Centre of cell (i, j, k) in the map frame.
  Pose2D CellPose(int i, int j, int k) const;
  const std::vector<float>& belief() const { return belief_; }
  const PoseEstimate& estimate() const { return estimate_; }

  // Visible for testing: the prediction step alone, and the correction step
  // alone (with CheckScan).
  void Predict(const OdometryDelta& delta);
  void Correct(const LaserScan& scan);

 private:
  size_t Index(int i, int j, int k) const { return (static_cast<size_t>(k) * ny_ + j) * nx_ + i; }
  void Normalize();
  void ComputeEstimate();
  void BlurXY(double sigma_cells);
  void BlurTheta(double sigma_bins);

  MarkovOptions options_;
  LaserOptions laser_;
  LikelihoodField field_;
  std::vector<int> beam_subset_;
  PreparedScan prepared_;
  Pose2D origin_;
  int nx_ = 0, ny_ = 0, nt_ = 0;
  double dtheta_ = 0.0;
  std::vector<uint8_t> free_;  // per (i, j)
  size_t free_count_ = 0;
  std::vector<float> belief_, scratch_, scratch2_;
  std::vector<float> kernel_;

  bool initialized_ = false;
  bool force_update_ = false;
  Pose2D odom_, odom_at_update_, estimate_at_update_;
  PoseEstimate estimate_;
};

}  // namespace annloc

#endif  // ANNLOC_LOCALIZATION_MARKOV_H_
