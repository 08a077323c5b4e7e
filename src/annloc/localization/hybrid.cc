#include "annloc/localization/hybrid.h"

#include <algorithm>
#include <cmath>

#include "annloc/common/error.h"

namespace annloc {
namespace {

std::shared_ptr<const DistanceMap> OrMake(std::shared_ptr<const DistanceMap> dm,
                                          const OccupancyGrid& grid,
                                          const MclOptions& o) {
  if (dm || o.sensor.type != SensorModelType::kLikelihoodField) return dm;
  Require(!grid.empty(), "hybrid: empty grid");
  return std::make_shared<const DistanceMap>(grid, o.sensor.max_distance);
}

}  // namespace

void HybridOptions::Validate() const {
  mcl.Validate();
  auto unit = [](double v, const char* key) {
    Require(std::isfinite(v) && v >= 0 && v <= 1,
            std::string("hybrid: '") + key + "' must be in [0, 1]");
  };
  Require(std::isfinite(proposal_fraction) && proposal_fraction > 0 &&
              proposal_fraction <= 1,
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
}

HybridLocalizer::HybridLocalizer(const OccupancyGrid& grid, const LaserOptions& laser,
                                 const HybridOptions& options,
                                 PoseMeasurementSource* source,
                                 std::shared_ptr<const DistanceMap> distance_map)
    : MclLocalizer(grid, laser, options.mcl,
                   OrMake(std::move(distance_map), grid, options.mcl)),
      hybrid_(options),
      source_(source) {
  hybrid_.Validate();
  Require(source_ != nullptr, "hybrid: needs a pose measurement source");
}

void HybridLocalizer::Reset(const Pose2D& initial, const Eigen::Matrix3d& cov) {
  MclLocalizer::Reset(initial, cov);
  w_slow_ = w_fast_ = 0.0;
  have_previous_ = false;
}

void HybridLocalizer::ResetGlobal() {
  MclLocalizer::ResetGlobal();
  w_slow_ = w_fast_ = 0.0;
  have_previous_ = false;
}

void HybridLocalizer::BeforeMeasurement(const LaserScan& scan) {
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
  const std::optional<PoseEstimate> z = source_->Measure(scan);
  if (!z || !z->valid || !z->pose.IsFinite() || !z->covariance.allFinite() ||
      z->confidence < hybrid_.min_source_confidence) {
    return;
  }
  ++hstats_.measurements;
  // The filter's view: the last estimate moved by odometry, with the spread
  // of the last update.
  const PoseEstimate& f = estimate_;
  const double spread = std::sqrt(std::max(0.0, f.covariance(0, 0) + f.covariance(1, 1)));
  const bool uncertain = f.confidence < hybrid_.uncertain_confidence ||
                         spread > hybrid_.uncertain_spread_m ||
                         (w_slow_ > 0 && w_fast_ / w_slow_ < hybrid_.likelihood_ratio);
  const Pose2D& moved = predicted_pose_;
  const bool disagrees =
      std::hypot(z->pose.x - moved.x, z->pose.y - moved.y) > hybrid_.disagree_distance_m ||
      std::abs(AngleDiff(z->pose.theta, moved.theta)) > hybrid_.disagree_angle;
  if (!uncertain && !disagrees) return;
  Eigen::Matrix3d cov = hybrid_.proposal_cov_scale * z->covariance;
  const double vxy = hybrid_.min_proposal_stddev_xy * hybrid_.min_proposal_stddev_xy;
  const double vt = hybrid_.min_proposal_stddev_theta * hybrid_.min_proposal_stddev_theta;
  cov(0, 0) = std::max(cov(0, 0), vxy);
  cov(1, 1) = std::max(cov(1, 1), vxy);
  cov(2, 2) = std::max(cov(2, 2), vt);
  const size_t n = poses_.size();
  const size_t k = std::max<size_t>(
      1, static_cast<size_t>(std::lround(hybrid_.proposal_fraction * n)));
  Pose2D draw;
  const double mean_w = 1.0 / static_cast<double>(n);
  for (size_t j = 0; j < k; ++j) {
    const size_t i = UniformIndex(rng_, n);
    DrawGaussian(z->pose, cov, 1, &draw);
    poses_[i] = draw;
    weights_[i] = mean_w;
  }
  double total = 0.0;
  for (double w : weights_) total += w;
  for (double& w : weights_) w /= total;
  ++hstats_.injections;
  hstats_.injected_particles += static_cast<long>(k);
  hstats_.last_uncertain = uncertain;
  hstats_.last_disagreed = disagrees;
}

}  // namespace annloc
