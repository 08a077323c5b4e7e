#include "annloc/localization/markov.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "Eigen/LU"
#include "annloc/common/error.h"

namespace annloc {
namespace {

std::shared_ptr<const DistanceMap> OrMake(std::shared_ptr<const DistanceMap> dm,
                                          const OccupancyGrid& grid, double cap,
                                          bool unknown_is_occupied) {
  if (dm) return dm;
  Require(!grid.empty(), "markov: empty grid");
  return std::make_shared<const DistanceMap>(grid, cap, unknown_is_occupied);
}

// Gaussian kernel of standard deviation 'sigma' (in cells), radius
// ceil(3 sigma), normalised; a single 1 for sigma below 0.05 cells.
void MakeKernel(double sigma, std::vector<float>* k) {
  k->clear();
  if (sigma < 0.05) {
    k->push_back(1.0f);
    return;
  }
  const int r = static_cast<int>(std::ceil(3.0 * sigma));
  double sum = 0.0;
  for (int i = -r; i <= r; ++i) sum += std::exp(-0.5 * i * i / (sigma * sigma));
  for (int i = -r; i <= r; ++i) {
    k->push_back(static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)) / sum));
  }
}

}  // namespace

void MarkovOptions::Validate() const {
  motion.Validate();
  sensor.Validate();
  Require(std::isfinite(xy_resolution) && xy_resolution > 0, "markov: 'xy_resolution' must be > 0");
  Require(angle_bins >= 4 && angle_bins <= 3600, "markov: 'angle_bins' must be in [4, 3600]");
  Require(std::isfinite(min_sigma_xy) && min_sigma_xy >= 0, "markov: 'min_sigma_xy' must be >= 0");
  Require(std::isfinite(min_sigma_theta) && min_sigma_theta >= 0,
          "markov: 'min_sigma_theta' must be >= 0");
  Require(std::isfinite(update_min_d) && update_min_d >= 0, "markov: 'update_min_d' must be >= 0");
  Require(std::isfinite(update_min_a) && update_min_a >= 0, "markov: 'update_min_a' must be >= 0");
  Require(std::isfinite(uniform_floor) && uniform_floor >= 0 && uniform_floor < 1,
          "markov: 'uniform_floor' must be in [0, 1)");
  Require(std::isfinite(estimate_window_m) && estimate_window_m > 0,
          "markov: 'estimate_window_m' must be > 0");
  Require(std::isfinite(estimate_window_theta) && estimate_window_theta > 0,
          "markov: 'estimate_window_theta' must be > 0");
}

MarkovLocalizer::MarkovLocalizer(const OccupancyGrid& grid, const LaserOptions& laser,
                                 const MarkovOptions& options,
                                 std::shared_ptr<const DistanceMap> distance_map)
    : options_(options),
      laser_(laser),
      field_(grid,
             OrMake(std::move(distance_map), grid, options.sensor.max_distance,
                    options.sensor.unknown_is_occupied),
             options.sensor, laser.max_range) {
  options_.Validate();
  laser_.Validate();
  Require(options_.xy_resolution >= grid.resolution() * (1 - 1e-9),
          "markov: 'xy_resolution' must be >= the grid's resolution");
  origin_ = grid.origin();
  const Eigen::Vector2d size = grid.size_m();
  nx_ = std::max(1, static_cast<int>(std::ceil(size.x() / options_.xy_resolution - 1e-9)));
  ny_ = std::max(1, static_cast<int>(std::ceil(size.y() / options_.xy_resolution - 1e-9)));
  nt_ = options_.angle_bins;
  dtheta_ = 2 * kPi / nt_;
  Require(static_cast<double>(nx_) * ny_ * nt_ <= 2e8,
          "markov: histogram too large (raise 'xy_resolution')");
  free_.assign(static_cast<size_t>(nx_) * ny_, 0);
  for (int j = 0; j < ny_; ++j) {
    for (int i = 0; i < nx_; ++i) {
      const Eigen::Vector2d g((i + 0.5) * options_.xy_resolution,
                              (j + 0.5) * options_.xy_resolution);
      if (grid.IsFreeAt(grid.GridToMap(g))) {
        free_[static_cast<size_t>(j) * nx_ + i] = 1;
        ++free_count_;
      }
    }
  }
  Require(free_count_ > 0, "markov: no free cell at 'xy_resolution'");
  const size_t n = static_cast<size_t>(nx_) * ny_ * nt_;
  belief_.assign(n, 0.0f);
  scratch_.assign(n, 0.0f);
  scratch2_.assign(n, 0.0f);
  beam_subset_ = EvenBeamSubset(laser_.beams, options_.sensor.max_beams);
}

size_t MarkovLocalizer::RuntimeBytes() const {
  return field_.ByteSize() + free_.size() +
         (belief_.size() + scratch_.size() + scratch2_.size()) * sizeof(float);
}

Pose2D MarkovLocalizer::CellPose(int i, int j, int k) const {
  const Eigen::Vector2d g((i + 0.5) * options_.xy_resolution, (j + 0.5) * options_.xy_resolution);
  const Eigen::Vector2d p = origin_ * g;
  return {p.x(), p.y(), NormalizeAngle(-kPi + (k + 0.5) * dtheta_)};
}

void MarkovLocalizer::Normalize() {
  double sum = 0.0;
  for (float v : belief_) sum += v;
  if (!(sum > 0) || !std::isfinite(sum)) {
    // Every hypothesis died (e.g. a scan from elsewhere): start over.
    const size_t n2 = free_.size();
    for (int k = 0; k < nt_; ++k) {
      for (size_t c = 0; c < n2; ++c) belief_[k * n2 + c] = free_[c];
    }
    sum = static_cast<double>(free_count_) * nt_;
  }
  const float inv = static_cast<float>(1.0 / sum);
  for (float& v : belief_) v *= inv;
}

void MarkovLocalizer::Reset(const Pose2D& initial, const Eigen::Matrix3d& cov) {
  Require(initial.IsFinite(), "markov: initial pose must be finite");
  CheckCovariance(cov, "markov: initial covariance");
  // Discretisation: a cell stands for a uniform block, variance res^2 / 12.
  Eigen::Matrix3d c = cov;
  c(0, 0) += options_.xy_resolution * options_.xy_resolution / 12;
  c(1, 1) += options_.xy_resolution * options_.xy_resolution / 12;
  c(2, 2) += dtheta_ * dtheta_ / 12;
  const Eigen::Matrix3d info = c.inverse();
  const size_t n2 = free_.size();
  for (int k = 0; k < nt_; ++k) {
    for (int j = 0; j < ny_; ++j) {
      for (int i = 0; i < nx_; ++i) {
        const size_t cell = static_cast<size_t>(j) * nx_ + i;
        float v = 0.0f;
        if (free_[cell]) {
          const Pose2D p = CellPose(i, j, k);
          const Eigen::Vector3d d(p.x - initial.x, p.y - initial.y,
                                  AngleDiff(p.theta, initial.theta));
          v = static_cast<float>(std::exp(-0.5 * d.dot(info * d)));
        }
        belief_[k * n2 + cell] = v;
      }
    }
  }
  Normalize();
  initialized_ = true;
  force_update_ = true;
  ComputeEstimate();
  odom_at_update_ = odom_;
  estimate_at_update_ = estimate_.pose;
}

void MarkovLocalizer::ResetGlobal() {
  const size_t n2 = free_.size();
  for (int k = 0; k < nt_; ++k) {
    for (size_t c = 0; c < n2; ++c) belief_[k * n2 + c] = free_[c];
  }
  Normalize();
  initialized_ = true;
  force_update_ = true;
  ComputeEstimate();
  odom_at_update_ = odom_;
  estimate_at_update_ = estimate_.pose;
}

void MarkovLocalizer::BlurXY(double sigma) {
  MakeKernel(sigma, &kernel_);
  if (kernel_.size() == 1) return;
  const int r = static_cast<int>(kernel_.size() / 2);
  const size_t n2 = free_.size();
  // Rows (x), belief_ -> scratch_; then columns (y), scratch_ -> belief_.
  for (int k = 0; k < nt_; ++k) {
    const float* in = belief_.data() + k * n2;
    float* out = scratch_.data() + k * n2;
    for (int j = 0; j < ny_; ++j) {
      const float* row = in + static_cast<size_t>(j) * nx_;
      float* orow = out + static_cast<size_t>(j) * nx_;
      for (int i = 0; i < nx_; ++i) {
        float s = 0.0f;
        const int lo = std::max(-r, -i), hi = std::min(r, nx_ - 1 - i);
        for (int m = lo; m <= hi; ++m) s += kernel_[m + r] * row[i + m];
        orow[i] = s;
      }
    }
    float* back = belief_.data() + k * n2;
    for (int j = 0; j < ny_; ++j) {
      float* orow = back + static_cast<size_t>(j) * nx_;
      std::fill(orow, orow + nx_, 0.0f);
      const int lo = std::max(-r, -j), hi = std::min(r, ny_ - 1 - j);
      for (int m = lo; m <= hi; ++m) {
        const float w = kernel_[m + r];
        const float* src = out + static_cast<size_t>(j + m) * nx_;
        for (int i = 0; i < nx_; ++i) orow[i] += w * src[i];
      }
    }
  }
}

void MarkovLocalizer::BlurTheta(double sigma) {
  MakeKernel(sigma, &kernel_);
  if (kernel_.size() == 1) return;
  const int r = static_cast<int>(kernel_.size() / 2);
  const size_t n2 = free_.size();
  std::fill(scratch_.begin(), scratch_.end(), 0.0f);
  for (int k = 0; k < nt_; ++k) {
    float* out = scratch_.data() + k * n2;
    for (int m = -r; m <= r; ++m) {
      const int src_k = ((k + m) % nt_ + nt_) % nt_;
      const float w = kernel_[m + r];
      const float* in = belief_.data() + src_k * n2;
      for (size_t c = 0; c < n2; ++c) out[c] += w * in[c];
    }
  }
  belief_.swap(scratch_);
}

void MarkovLocalizer::Predict(const OdometryDelta& d) {
  const size_t n2 = free_.size();
  const double res = options_.xy_resolution;
  std::fill(scratch2_.begin(), scratch2_.end(), 0.0f);
  // Heading change in bins, split between two destination slices.
  const double dk = (d.rot1 + d.rot2) / dtheta_;
  const int dk0 = static_cast<int>(std::floor(dk));
  const float fk = static_cast<float>(dk - dk0);
  for (int k = 0; k < nt_; ++k) {
    // Translation of slice k along its heading, in the grid frame (cells).
    const double heading = -kPi + (k + 0.5) * dtheta_ + d.rot1 - origin_.theta;
    const double sx = d.trans * std::cos(heading) / res;
    const double sy = d.trans * std::sin(heading) / res;
    const int ix = static_cast<int>(std::floor(sx));
    const int iy = static_cast<int>(std::floor(sy));
    const float fx = static_cast<float>(sx - ix), fy = static_cast<float>(sy - iy);
    const float w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy);
    const float w01 = (1 - fx) * fy, w11 = fx * fy;
    const float* in = belief_.data() + k * n2;
    const int k0 = ((k + dk0) % nt_ + nt_) % nt_;
    const int k1 = (k0 + 1) % nt_;
    float* out0 = scratch2_.data() + k0 * n2;
    float* out1 = scratch2_.data() + k1 * n2;
    // Push (splat) mass: source cell (i, j) -> (i + sx, j + sy).
    for (int j = 0; j < ny_; ++j) {
      for (int i = 0; i < nx_; ++i) {
        const float v = in[static_cast<size_t>(j) * nx_ + i];
        if (v == 0.0f) continue;
        const int ti = i + ix, tj = j + iy;
        const float parts[4] = {w00 * v, w10 * v, w01 * v, w11 * v};
        const int di[4] = {0, 1, 0, 1}, dj[4] = {0, 0, 1, 1};
        for (int q = 0; q < 4; ++q) {
          const int a = ti + di[q], b = tj + dj[q];
          if (a < 0 || b < 0 || a >= nx_ || b >= ny_) continue;
          const size_t c = static_cast<size_t>(b) * nx_ + a;
          out0[c] += (1 - fk) * parts[q];
          out1[c] += fk * parts[q];
        }
      }
    }
  }
  belief_.swap(scratch2_);
  // Motion noise (Table 5.6 variances) as blurs.
  const OdometryNoise& n = options_.motion;
  const double r1 = d.rot1 * d.rot1, t = d.trans * d.trans, r2 = d.rot2 * d.rot2;
  const double var_rot1 = n.alpha1 * r1 + n.alpha2 * t;
  const double var_rot2 = n.alpha1 * r2 + n.alpha2 * t;
  const double var_trans = n.alpha3 * t + n.alpha4 * (r1 + r2);
  const double sigma_xy =
      std::hypot(std::sqrt(std::max(var_trans, t * var_rot1)), options_.min_sigma_xy);
  const double sigma_theta = std::hypot(std::sqrt(var_rot1 + var_rot2), options_.min_sigma_theta);
  BlurXY(sigma_xy / res);
  BlurTheta(sigma_theta / dtheta_);
  // Occupied cells cannot hold the robot.
  for (int k = 0; k < nt_; ++k) {
    float* b = belief_.data() + k * n2;
    for (size_t c = 0; c < n2; ++c) {
      if (!free_[c]) b[c] = 0.0f;
    }
  }
  Normalize();
}

void MarkovLocalizer::Correct(const LaserScan& scan) {
  CheckScan(scan, laser_, name());
  PrepareScan(scan, laser_, beam_subset_, &prepared_);
  const size_t n2 = free_.size();
  const size_t m = prepared_.end_x.size();
  const double res = options_.xy_resolution;
  const float gamma = static_cast<float>(options_.sensor.exponent);
  std::vector<float>& loglik = scratch_;
  float best = -std::numeric_limits<float>::infinity();
  std::vector<float> ox(m), oy(m);
  const Pose2D inv = origin_.inverse();
  for (int k = 0; k < nt_; ++k) {
    // Endpoint offsets for heading k in the grid frame.
    const double a = -kPi + (k + 0.5) * dtheta_ + inv.theta;
    const float c = static_cast<float>(std::cos(a)), s = static_cast<float>(std::sin(a));
    for (size_t b = 0; b < m; ++b) {
      ox[b] = c * prepared_.end_x[b] - s * prepared_.end_y[b];
      oy[b] = s * prepared_.end_x[b] + c * prepared_.end_y[b];
    }
    float* out = loglik.data() + k * n2;
    const float* bel = belief_.data() + k * n2;
    for (int j = 0; j < ny_; ++j) {
      for (int i = 0; i < nx_; ++i) {
        const size_t cell = static_cast<size_t>(j) * nx_ + i;
        if (!free_[cell] || bel[cell] == 0.0f) {
          out[cell] = -std::numeric_limits<float>::infinity();
          continue;
        }
        const float gx = static_cast<float>((i + 0.5) * res);
        const float gy = static_cast<float>((j + 0.5) * res);
        float sum = 0.0f;
        for (size_t b = 0; b < m; ++b) {
          sum += field_.GridPointLogLikelihood(gx + ox[b], gy + oy[b]);
        }
        out[cell] = gamma * sum;
        best = std::max(best, out[cell]);
      }
    }
  }
  if (!std::isfinite(best)) {
    Normalize();
    return;
  }
  for (size_t q = 0; q < belief_.size(); ++q) {
    belief_[q] = loglik[q] == -std::numeric_limits<float>::infinity()
                     ? 0.0f
                     : belief_[q] * std::exp(loglik[q] - best);
  }
  Normalize();
  if (options_.uniform_floor > 0) {
    const float floor =
        static_cast<float>(options_.uniform_floor / (static_cast<double>(free_count_) * nt_));
    for (int k = 0; k < nt_; ++k) {
      float* b = belief_.data() + k * n2;
      for (size_t c = 0; c < n2; ++c) {
        if (free_[c]) b[c] = std::max(b[c], floor);
      }
    }
    Normalize();
  }
}

void MarkovLocalizer::ComputeEstimate() {
  const size_t best =
      static_cast<size_t>(std::max_element(belief_.begin(), belief_.end()) - belief_.begin());
  const size_t n2 = free_.size();
  const int bk = static_cast<int>(best / n2);
  const int bj = static_cast<int>((best % n2) / nx_);
  const int bi = static_cast<int>(best % nx_);
  const int wr = static_cast<int>(std::ceil(options_.estimate_window_m / options_.xy_resolution));
  const int wt = std::min((nt_ - 1) / 2,
                          static_cast<int>(std::ceil(options_.estimate_window_theta / dtheta_)));
  std::vector<Pose2D> poses;
  std::vector<double> weights;
  for (int dk = -wt; dk <= wt; ++dk) {
    const int k = ((bk + dk) % nt_ + nt_) % nt_;
    for (int j = std::max(0, bj - wr); j <= std::min(ny_ - 1, bj + wr); ++j) {
      for (int i = std::max(0, bi - wr); i <= std::min(nx_ - 1, bi + wr); ++i) {
        const double p = belief_[Index(i, j, k)];
        if (p <= 0) continue;
        poses.push_back(CellPose(i, j, k));
        weights.push_back(p);
      }
    }
  }
  PoseMoments mo = WeightedPoseMoments(poses, weights);
  const double res = options_.xy_resolution;
  mo.covariance(0, 0) += res * res / 12;
  mo.covariance(1, 1) += res * res / 12;
  mo.covariance(2, 2) += dtheta_ * dtheta_ / 12;
  estimate_.pose = mo.mean;
  estimate_.covariance = mo.covariance;
  estimate_.confidence = std::clamp(mo.total_weight, 0.0, 1.0);
  estimate_.valid = true;
}

PoseEstimate MarkovLocalizer::Update(const OdometryPair& odom, const LaserScan& scan) {
  CheckScan(scan, laser_, name());
  Require(odom.previous.IsFinite() && odom.current.IsFinite(),
          "markov: odometry poses must be finite");
  if (!initialized_) return PoseEstimate{};
  odom_ = odom_ * Between(odom.previous, odom.current);
  const Pose2D moved = Between(odom_at_update_, odom_);
  const bool due = force_update_ || std::hypot(moved.x, moved.y) >= options_.update_min_d ||
                   std::abs(moved.theta) >= options_.update_min_a;
  if (!due) {
    PoseEstimate e = estimate_;
    e.pose = estimate_at_update_ * moved;
    return e;
  }
  force_update_ = false;
  Predict(OdometryDelta::Between(odom_at_update_, odom_));
  odom_at_update_ = odom_;
  Correct(scan);
  ComputeEstimate();
  estimate_at_update_ = estimate_.pose;
  return estimate_;
}

}  // namespace annloc
