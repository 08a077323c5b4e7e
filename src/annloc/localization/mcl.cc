#include "annloc/localization/mcl.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "Eigen/Cholesky"
#include "annloc/common/error.h"

namespace annloc {
namespace {

constexpr int kMaxParticles = 10000000;

// log(sum_i exp(a_i + b_i)) without overflow; b may be null (all 0).
double LogSumExp(const std::vector<double>& a, const std::vector<double>* b) {
  double m = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, a[i] + (b ? (*b)[i] : 0.0));
  if (!std::isfinite(m)) return m;
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += std::exp(a[i] + (b ? (*b)[i] : 0.0) - m);
  return m + std::log(s);
}

}  // namespace

void MclOptions::Validate() const {
  motion.Validate();
  sensor.Validate();
  Require(min_particles >= 1 && min_particles <= max_particles,
          "mcl: 'min_particles' must be in [1, max_particles]");
  Require(max_particles <= kMaxParticles, "mcl: 'max_particles' must be <= 10^7");
  Require(global_particles == 0 ||
              (global_particles >= min_particles && global_particles <= kMaxParticles),
          "mcl: 'global_particles' must be 0 or in [min_particles, 10^7]");
  Require(std::isfinite(kld_err) && kld_err > 0, "mcl: 'kld_err' must be > 0");
  Require(std::isfinite(kld_z), "mcl: 'kld_z' must be finite");
  Require(std::isfinite(kld_bin_xy) && kld_bin_xy > 0, "mcl: 'kld_bin_xy' must be > 0");
  Require(std::isfinite(kld_bin_theta) && kld_bin_theta > 0 && kld_bin_theta <= 2 * kPi,
          "mcl: 'kld_bin_theta' must be in (0, 2 pi]");
  Require(recovery_alpha_slow >= 0 && recovery_alpha_fast <= 1 &&
              (recovery_alpha_slow == 0 ? recovery_alpha_fast >= 0
                                        : recovery_alpha_slow < recovery_alpha_fast),
          "mcl: need 0 <= 'recovery_alpha_slow' < 'recovery_alpha_fast' <= 1");
  Require(std::isfinite(update_min_d) && update_min_d >= 0, "mcl: 'update_min_d' must be >= 0");
  Require(std::isfinite(update_min_a) && update_min_a >= 0, "mcl: 'update_min_a' must be >= 0");
  Require(resample_interval >= 1, "mcl: 'resample_interval' must be >= 1");
  Require(std::isfinite(cluster_spread_m) && cluster_spread_m > 0,
          "mcl: 'cluster_spread_m' must be > 0");
  Require(std::isfinite(confidence_stddev_m) && confidence_stddev_m > 0,
          "mcl: 'confidence_stddev_m' must be > 0");
}

MclLocalizer::MclLocalizer(const OccupancyGrid& grid, const LaserOptions& laser,
                           const MclOptions& options)
    : MclLocalizer(grid, laser, options,
                   options.sensor.type == SensorModelType::kLikelihoodField
                       ? std::make_shared<const DistanceMap>(grid, options.sensor.max_distance,
                                                             options.sensor.unknown_is_occupied)
                       : nullptr) {}

MclLocalizer::MclLocalizer(const OccupancyGrid& grid, const LaserOptions& laser,
                           const MclOptions& options,
                           std::shared_ptr<const DistanceMap> distance_map)
    : rng_(options.seed),
      options_(options),
      laser_(laser),
      bins_(options.kld_bin_xy, options.kld_bin_theta) {
  options_.Validate();
  laser_.Validate();
  Require(!grid.empty(), "mcl: empty grid");
  if (options_.sensor.type == SensorModelType::kLikelihoodField) {
    field_.emplace(grid, std::move(distance_map), options_.sensor, laser_.max_range);
  } else {
    caster_.emplace(grid);
  }
  Init(grid);
}

void MclLocalizer::Init(const OccupancyGrid& grid) {
  grid_width_ = grid.width();
  grid_resolution_ = grid.resolution();
  grid_origin_ = grid.origin();
  for (int y = 0; y < grid.height(); ++y) {
    for (int x = 0; x < grid.width(); ++x) {
      if (grid.state(x, y) == CellState::kFree) {
        free_cells_.push_back(static_cast<uint32_t>(grid.Linear({x, y})));
      }
    }
  }
  Require(!free_cells_.empty(), "mcl: the grid has no free cell");
  beam_subset_ = EvenBeamSubset(laser_.beams, options_.sensor.max_beams);
  const size_t cap =
      static_cast<size_t>(std::max(options_.max_particles, options_.global_particles));
  poses_.reserve(cap);
  weights_.reserve(cap);
  for (auto* v : {&gx_, &gy_, &gc_, &gs_}) v->reserve(cap);
  loglik_.reserve(cap);
  indices_.reserve(cap);
  new_poses_.reserve(cap);
  scratch_weights_.reserve(cap);
  bins_.Reserve(cap);
  prepared_.end_x.reserve(beam_subset_.size());
  prepared_.end_y.reserve(beam_subset_.size());
  prepared_.range.reserve(beam_subset_.size());
  prepared_.angle.reserve(beam_subset_.size());
}

size_t MclLocalizer::RuntimeBytes() const {
  size_t bytes = free_cells_.capacity() * sizeof(uint32_t);
  if (field_) bytes += field_->ByteSize();
  if (caster_) {  // the caster's blocking mask, one byte per cell
    bytes += static_cast<size_t>(caster_->grid().width()) * caster_->grid().height();
  }
  const size_t cap = poses_.capacity();
  bytes += cap * (sizeof(Pose2D) * 2 + sizeof(double) * 3 + sizeof(float) * 4 + sizeof(uint32_t));
  return bytes;
}

Pose2D MclLocalizer::RandomFreePose() {
  const uint32_t cell = free_cells_[UniformIndex(rng_, free_cells_.size())];
  const int cx = static_cast<int>(cell % grid_width_);
  const int cy = static_cast<int>(cell / grid_width_);
  const double gx = (cx + UniformUnit(rng_)) * grid_resolution_;
  const double gy = (cy + UniformUnit(rng_)) * grid_resolution_;
  const Eigen::Vector2d p = grid_origin_ * Eigen::Vector2d(gx, gy);
  return {p.x(), p.y(), Uniform(rng_, -kPi, kPi)};
}

void MclLocalizer::DrawGaussian(const Pose2D& mean, const Eigen::Matrix3d& cov, size_t n,
                                Pose2D* out) {
  const Eigen::LLT<Eigen::Matrix3d> llt(cov + 1e-12 * Eigen::Matrix3d::Identity());
  const Eigen::Matrix3d l = llt.matrixL();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d z(StandardNormal(rng_), StandardNormal(rng_), StandardNormal(rng_));
    const Eigen::Vector3d d = l * z;
    out[i] = {mean.x + d.x(), mean.y + d.y(), NormalizeAngle(mean.theta + d.z())};
  }
}

void MclLocalizer::Reset(const Pose2D& initial, const Eigen::Matrix3d& cov) {
  Require(initial.IsFinite(), "mcl: initial pose must be finite");
  CheckCovariance(cov, "mcl: initial covariance");
  const size_t n = static_cast<size_t>(options_.max_particles);
  poses_.resize(n);
  DrawGaussian(initial, cov, n, poses_.data());
  weights_.assign(n, 1.0 / n);
  initialized_ = true;
  force_update_ = true;
  updates_since_resample_ = 0;
  w_slow_ = w_fast_ = 0.0;
  ComputeEstimate();
  // Motion is counted from here; the estimate follows odometry from here.
  odom_at_update_ = odom_;
  estimate_at_update_ = estimate_.pose;
  predicted_pose_ = estimate_.pose;
}

void MclLocalizer::ResetGlobal() {
  const size_t n = static_cast<size_t>(options_.global_particles > 0 ? options_.global_particles
                                                                     : options_.max_particles);
  poses_.resize(n);
  for (size_t i = 0; i < n; ++i) poses_[i] = RandomFreePose();
  weights_.assign(n, 1.0 / n);
  initialized_ = true;
  force_update_ = true;
  updates_since_resample_ = 0;
  w_slow_ = w_fast_ = 0.0;
  ComputeEstimate();
  // Motion is counted from here; the estimate follows odometry from here.
  odom_at_update_ = odom_;
  estimate_at_update_ = estimate_.pose;
  predicted_pose_ = estimate_.pose;
}

double MclLocalizer::ScanLogLikelihood(const Pose2D& pose, const LaserScan& scan) {
  CheckScan(scan, laser_, "mcl");
  PrepareScan(scan, laser_, beam_subset_, &prepared_);
  if (field_) return field_->ScanLogLikelihood(pose, prepared_);
  return BeamModelScanLogLikelihood(*caster_, pose, prepared_, options_.sensor);
}

PoseEstimate MclLocalizer::Update(const OdometryPair& odom, const LaserScan& scan) {
  CheckScan(scan, laser_, name());
  Require(odom.previous.IsFinite() && odom.current.IsFinite(),
          name() + ": odometry poses must be finite");
  stats_.filter_updated = false;
  if (!initialized_) return PoseEstimate{};
  odom_ = odom_ * Between(odom.previous, odom.current);
  const Pose2D moved = Between(odom_at_update_, odom_);
  const bool due = force_update_ || std::hypot(moved.x, moved.y) >= options_.update_min_d ||
                   std::abs(moved.theta) >= options_.update_min_a;
  if (!due) {
    // Between updates, the estimate follows the odometry (AMCL's map->odom
    // transform does the same).
    PoseEstimate e = estimate_;
    e.pose = estimate_at_update_ * moved;
    return e;
  }
  force_update_ = false;
  predicted_pose_ = estimate_at_update_ * moved;
  MotionUpdate(OdometryDelta::Between(odom_at_update_, odom_));
  odom_at_update_ = odom_;
  BeforeMeasurement(scan);
  SensorUpdate(scan);
  ComputeEstimate();
  if (++updates_since_resample_ >= options_.resample_interval) {
    Resample();
    updates_since_resample_ = 0;
  }
  stats_.filter_updated = true;
  ++stats_.filter_updates;
  estimate_at_update_ = estimate_.pose;
  return estimate_;
}

void MclLocalizer::MotionUpdate(const OdometryDelta& d) {
  // sample_motion_model_odometry (Table 5.6) for every particle, with the
  // standard deviations computed once: the same draws, in the same order, as
  // SampleOdometryDelta.
  const OdometryNoise& n = options_.motion;
  const double r1 = d.rot1 * d.rot1, t = d.trans * d.trans, r2 = d.rot2 * d.rot2;
  const double s_rot1 = std::sqrt(n.alpha1 * r1 + n.alpha2 * t);
  const double s_trans = std::sqrt(n.alpha3 * t + n.alpha4 * (r1 + r2));
  const double s_rot2 = std::sqrt(n.alpha1 * r2 + n.alpha2 * t);
  const bool noisy = s_rot1 > 0 || s_trans > 0 || s_rot2 > 0;
  for (Pose2D& p : poses_) {
    double rot1 = d.rot1, trans = d.trans, rot2 = d.rot2;
    if (noisy) {
      rot1 -= s_rot1 * StandardNormal(rng_);
      trans -= s_trans * StandardNormal(rng_);
      rot2 -= s_rot2 * StandardNormal(rng_);
    }
    const double heading = p.theta + rot1;
    p.x += trans * std::cos(heading);
    p.y += trans * std::sin(heading);
    p.theta = NormalizeAngle(heading + rot2);
  }
}

void MclLocalizer::SensorUpdate(const LaserScan& scan) {
  PrepareScan(scan, laser_, beam_subset_, &prepared_);
  const size_t n = poses_.size();
  loglik_.resize(n);
  if (field_) {
    gx_.resize(n);
    gy_.resize(n);
    gc_.resize(n);
    gs_.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const Pose2D g = field_->ToGridFrame(poses_[i]);
      gx_[i] = static_cast<float>(g.x);
      gy_[i] = static_cast<float>(g.y);
      gc_[i] = static_cast<float>(std::cos(g.theta));
      gs_[i] = static_cast<float>(std::sin(g.theta));
    }
    if (options_.sensor.beam_skip) {
      field_->ScanLogLikelihoodGridBeamSkip(gx_.data(), gy_.data(), gc_.data(), gs_.data(), n,
                                            prepared_, &beam_scratch_, loglik_.data());
    } else {
      field_->ScanLogLikelihoodGrid(gx_.data(), gy_.data(), gc_.data(), gs_.data(), n, prepared_,
                                    loglik_.data());
    }
  } else {
    for (size_t i = 0; i < n; ++i) {
      loglik_[i] = BeamModelScanLogLikelihood(*caster_, poses_[i], prepared_, options_.sensor);
    }
  }
  const double gamma = options_.sensor.exponent;
  for (double& l : loglik_) l *= gamma;
  // Posterior weights w_i ~ w_i * p(z | x_i)^gamma, in the log domain.
  scratch_weights_.resize(n);
  // After a resampling every weight is the same: one log serves them all.
  const double w0 = n > 0 ? weights_[0] : 0.0;
  if (std::all_of(weights_.begin(), weights_.end(), [w0](double w) { return w == w0; })) {
    std::fill(scratch_weights_.begin(), scratch_weights_.end(), std::log(std::max(w0, 1e-300)));
  } else {
    for (size_t i = 0; i < n; ++i) {
      scratch_weights_[i] = std::log(std::max(weights_[i], 1e-300));
    }
  }
  const double log_total = LogSumExp(loglik_, &scratch_weights_);
  // Augmented MCL: w_avg = sum_i w_i p(z | x_i) (Table 8.3 line 6 with the
  // prior weights of a not-yet-resampled set), per beam.
  const int beams_used = field_ ? static_cast<int>(prepared_.end_x.size()) : prepared_.used_beams;
  const double w_avg = std::exp(log_total / std::max(1, beams_used));
  if (options_.recovery_alpha_fast > 0) {
    if (w_slow_ == 0.0) {
      w_slow_ = w_fast_ = w_avg;
    } else {
      w_slow_ += options_.recovery_alpha_slow * (w_avg - w_slow_);
      w_fast_ += options_.recovery_alpha_fast * (w_avg - w_fast_);
    }
  }
  stats_.w_avg = w_avg;
  stats_.w_slow = w_slow_;
  stats_.w_fast = w_fast_;
  for (size_t i = 0; i < n; ++i) {
    weights_[i] = std::exp(loglik_[i] + scratch_weights_[i] - log_total);
  }
}

void MclLocalizer::ComputeEstimate() {
  PoseMoments all = WeightedPoseMoments(poses_, weights_);
  double cluster_weight = 1.0;
  if (std::sqrt(all.covariance(0, 0) + all.covariance(1, 1)) > options_.cluster_spread_m) {
    int count = 0;
    const std::vector<int> label = ClusterPoses(poses_, bins_, &count);
    std::vector<double> mass(count, 0.0);
    for (size_t i = 0; i < poses_.size(); ++i) mass[label[i]] += weights_[i];
    const int best = static_cast<int>(std::max_element(mass.begin(), mass.end()) - mass.begin());
    scratch_weights_.resize(poses_.size());
    for (size_t i = 0; i < poses_.size(); ++i) {
      scratch_weights_[i] = label[i] == best ? weights_[i] : 0.0;
    }
    all = WeightedPoseMoments(poses_, scratch_weights_);
    cluster_weight = mass[best];
  }
  estimate_.pose = all.mean;
  estimate_.covariance = all.covariance;
  estimate_.confidence =
      cluster_weight * ConfidenceFromCovariance(all.covariance, options_.confidence_stddev_m);
  estimate_.valid = true;
  stats_.particles = poses_.size();
}

void MclLocalizer::Resample() {
  const double p_random = (options_.recovery_alpha_fast > 0 && w_slow_ > 0)
                              ? std::max(0.0, 1.0 - w_fast_ / w_slow_)
                              : 0.0;
  stats_.random_fraction = p_random;
  const size_t n_old = poses_.size();
  const size_t m_max = options_.kld_sampling ? static_cast<size_t>(options_.max_particles) : n_old;
  const size_t m_min = static_cast<size_t>(options_.min_particles);
  // A systematic sample of the largest admissible size; with KLD-sampling it
  // is consumed in random order (a partial Fisher-Yates shuffle), so every
  // prefix is still an unbiased sample: E[copies of i in n draws] = n w_i.
  LowVarianceResample(weights_, m_max, rng_, &indices_);
  new_poses_.clear();
  bins_.Clear();
  size_t target = m_max;
  for (size_t j = 0; j < m_max; ++j) {
    if (options_.kld_sampling) {
      const size_t k = j + static_cast<size_t>(UniformIndex(rng_, m_max - j));
      std::swap(indices_[j], indices_[k]);
    }
    const Pose2D p =
        (p_random > 0 && UniformUnit(rng_) < p_random) ? RandomFreePose() : poses_[indices_[j]];
    new_poses_.push_back(p);
    if (bins_.Insert(p.x, p.y, p.theta) && options_.kld_sampling) {
      target = std::clamp(KldBound(bins_.size(), options_.kld_err, options_.kld_z), m_min, m_max);
    }
    if (options_.kld_sampling && new_poses_.size() >= std::max(target, m_min)) break;
  }
  poses_.swap(new_poses_);
  weights_.assign(poses_.size(), 1.0 / poses_.size());
  stats_.particles = poses_.size();
  stats_.bins = bins_.size();
}

}  // namespace annloc
