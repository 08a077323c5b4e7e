#include "annloc/localization/sensor_model.h"

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <string>

#include "annloc/common/error.h"

namespace annloc {
namespace {

double NormalPdf(double x, double sigma) {
  return std::exp(-0.5 * x * x / (sigma * sigma)) / (std::sqrt(2 * kPi) * sigma);
}
double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

void RequireNonNegative(double v, const char* key) {
  Require(std::isfinite(v) && v >= 0, std::string("sensor model: '") + key + "' must be >= 0");
}

}  // namespace

void SensorModelOptions::Validate() const {
  Require(max_beams >= 1 && max_beams <= 100000,
          "sensor model: 'max_beams' must be in [1, 100000]");
  Require(std::isfinite(z_hit) && z_hit > 0, "sensor model: 'z_hit' must be > 0");
  RequireNonNegative(z_short, "z_short");
  RequireNonNegative(z_max, "z_max");
  RequireNonNegative(z_rand, "z_rand");
  Require(std::isfinite(sigma_hit) && sigma_hit > 0, "sensor model: 'sigma_hit' must be > 0");
  Require(std::isfinite(lambda_short) && lambda_short > 0,
          "sensor model: 'lambda_short' must be > 0");
  Require(std::isfinite(max_distance) && max_distance > 0,
          "sensor model: 'max_distance' must be > 0");
  Require(std::isfinite(beam_skip_distance) && beam_skip_distance > 0,
          "sensor model: 'beam_skip_distance' must be > 0");
  Require(
      std::isfinite(beam_skip_threshold) && beam_skip_threshold >= 0 && beam_skip_threshold <= 1,
      "sensor model: 'beam_skip_threshold' must be in [0, 1]");
  Require(std::isfinite(beam_skip_error_threshold) && beam_skip_error_threshold > 0 &&
              beam_skip_error_threshold <= 1,
          "sensor model: 'beam_skip_error_threshold' must be in (0, 1]");
  Require(std::isfinite(exponent) && exponent > 0 && exponent <= 1,
          "sensor model: 'exponent' must be in (0, 1]");
}

std::vector<int> EvenBeamSubset(int beams, int max_beams) {
  Require(beams >= 1 && max_beams >= 1, "beam subset: counts must be >= 1");
  const int m = std::min(beams, max_beams);
  std::vector<int> out(m);
  for (int j = 0; j < m; ++j) {
    out[j] = static_cast<int>(static_cast<int64_t>(j) * beams / m);
  }
  return out;
}

double LikelihoodFieldBeamProbability(double dist, const SensorModelOptions& o, double max_range) {
  return o.z_hit * NormalPdf(dist, o.sigma_hit) + o.z_rand / max_range;
}

double BeamModelProbability(double z, double z_star, const SensorModelOptions& o,
                            double max_range) {
  double p = 0.0;
  if (z >= 0 && z <= max_range) {
    const double eta =
        1.0 / (NormalCdf((max_range - z_star) / o.sigma_hit) - NormalCdf(-z_star / o.sigma_hit));
    p += o.z_hit * eta * NormalPdf(z - z_star, o.sigma_hit);
  }
  if (z >= 0 && z <= z_star && z_star > 0) {
    const double eta = 1.0 / (1.0 - std::exp(-o.lambda_short * z_star));
    p += o.z_short * eta * o.lambda_short * std::exp(-o.lambda_short * z);
  }
  if (z >= max_range) p += o.z_max;
  if (z >= 0 && z < max_range) p += o.z_rand / max_range;
  return p;
}

void PrepareScan(const LaserScan& scan, const LaserOptions& laser, const std::vector<int>& subset,
                 PreparedScan* out) {
  out->end_x.clear();
  out->end_y.clear();
  out->range.clear();
  out->angle.clear();
  out->mount = laser.mount;
  out->max_range = laser.max_range;
  out->used_beams = static_cast<int>(subset.size());
  const double c = std::cos(laser.mount.theta), s = std::sin(laser.mount.theta);
  // Compare in float: the laser stores max_range as a float.
  const float max_f = static_cast<float>(laser.max_range);
  for (int i : subset) {
    const bool no_return = !(scan.ranges[i] < max_f);
    const double r = no_return ? laser.max_range : scan.ranges[i];
    const double a = scan.BeamAngle(i);
    out->range.push_back(static_cast<float>(r));
    out->angle.push_back(static_cast<float>(NormalizeAngle(a + laser.mount.theta)));
    // Thrun Table 6.3 skips max-range readings (no return).
    if (no_return) continue;
    const double lx = r * std::cos(a), ly = r * std::sin(a);
    out->end_x.push_back(static_cast<float>(laser.mount.x + c * lx - s * ly));
    out->end_y.push_back(static_cast<float>(laser.mount.y + s * lx + c * ly));
  }
}

LikelihoodField::LikelihoodField(const OccupancyGrid& grid, const SensorModelOptions& options,
                                 double max_range)
    : options_(options) {
  options_.Validate();
  distance_map_ =
      std::make_shared<const DistanceMap>(grid, options.max_distance, options.unknown_is_occupied);
  Build(grid, max_range);
}

LikelihoodField::LikelihoodField(const OccupancyGrid& grid,
                                 std::shared_ptr<const DistanceMap> distance_map,
                                 const SensorModelOptions& options, double max_range)
    : distance_map_(std::move(distance_map)), options_(options) {
  options_.Validate();
  Require(distance_map_ != nullptr, "likelihood field: no distance map");
  Require(std::abs(distance_map_->resolution() - grid.resolution()) < 1e-9 * grid.resolution(),
          "likelihood field: distance map 'resolution' " +
              std::to_string(distance_map_->resolution()) + " m differs from the grid's " +
              std::to_string(grid.resolution()) + " m");
  Require(distance_map_->width() == grid.width() && distance_map_->height() == grid.height(),
          "likelihood field: distance map size differs from the grid's "
          "'width'/'height'");
  Require(std::abs(distance_map_->max_distance() - options.max_distance) < 1e-9,
          "likelihood field: distance map cap differs from 'max_distance'");
  Build(grid, max_range);
}

void LikelihoodField::Build(const OccupancyGrid& grid, double max_range) {
  Require(std::isfinite(max_range) && max_range > 0,
          "likelihood field: laser 'max_range' must be > 0");
  Require(!grid.empty(), "likelihood field: empty grid");
  width_ = grid.width();
  height_ = grid.height();
  inv_resolution_ = static_cast<float>(1.0 / grid.resolution());
  origin_inv_ = grid.origin().inverse();
  const std::vector<float>& d = distance_map_->data();
  table_.resize(d.size());
  for (size_t i = 0; i < d.size(); ++i) {
    table_[i] =
        static_cast<float>(std::log(LikelihoodFieldBeamProbability(d[i], options_, max_range)));
  }
  log_off_map_ = static_cast<float>(
      std::log(LikelihoodFieldBeamProbability(options_.max_distance, options_, max_range)));
  log_fits_ = static_cast<float>(std::log(LikelihoodFieldBeamProbability(
      std::min(options_.beam_skip_distance, options_.max_distance), options_, max_range)));
}

double LikelihoodField::PointLogLikelihood(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d g = origin_inv_ * p;
  const double fx = g.x() * inv_resolution_, fy = g.y() * inv_resolution_;
  if (fx >= 0 && fy >= 0 && fx < width_ && fy < height_) {
    return table_[static_cast<size_t>(fy) * width_ + static_cast<size_t>(fx)];
  }
  return log_off_map_;
}

double LikelihoodField::ScanLogLikelihood(const Pose2D& pose, const PreparedScan& scan) const {
  const Pose2D g = ToGridFrame(pose);
  const float x = static_cast<float>(g.x), y = static_cast<float>(g.y);
  const float c = static_cast<float>(std::cos(g.theta));
  const float s = static_cast<float>(std::sin(g.theta));
  double out = 0.0;
  ScanLogLikelihoodGrid(&x, &y, &c, &s, 1, scan, &out);
  return out;
}

namespace {

// A beam endpoint (ex, ey) (laser frame, cells) of a pose at (x, y) with
// heading (c, s) (cells), in grid cells. With FMA hardware the roundings are
// spelled out, so that the vector path below rounds exactly alike.
#ifdef __FMA__
inline float EndpointX(float x, float c, float s, float ex, float ey) {
  return std::fma(-s, ey, std::fma(c, ex, x));
}
inline float EndpointY(float y, float c, float s, float ex, float ey) {
  return std::fma(c, ey, std::fma(s, ex, y));
}
#else
inline float EndpointX(float x, float c, float s, float ex, float ey) {
  return x + c * ex - s * ey;
}
inline float EndpointY(float y, float c, float s, float ex, float ey) {
  return y + s * ex + c * ey;
}
#endif

}  // namespace

void LikelihoodField::ScanLogLikelihoodGrid(const float* gx, const float* gy, const float* gc,
                                            const float* gs, size_t n, const PreparedScan& scan,
                                            double* out) const {
  const size_t m = scan.end_x.size();
  const float* ex = scan.end_x.data();
  const float* ey = scan.end_y.data();
  const float inv = inv_resolution_;
  const float w = static_cast<float>(width_), h = static_cast<float>(height_);
  const float* table = table_.data();
  const int width = width_;
  const float off = log_off_map_;
  size_t i = 0;
#if defined(__AVX512F__) && defined(__FMA__)
  // Sixteen poses per vector, beam by beam: each lane adds its pose's beams
  // in order with the same roundings as the scalar loop below (the same
  // float sums, bit for bit), the table read by one masked gather.
  const __m512 vinv = _mm512_set1_ps(inv), vw = _mm512_set1_ps(w), vh = _mm512_set1_ps(h);
  const __m512 zero = _mm512_setzero_ps(), voff = _mm512_set1_ps(off);
  const __m512i vwidth = _mm512_set1_epi32(width);
  for (; i + 16 <= n; i += 16) {
    const __m512 x = _mm512_mul_ps(_mm512_loadu_ps(gx + i), vinv);
    const __m512 y = _mm512_mul_ps(_mm512_loadu_ps(gy + i), vinv);
    const __m512 c = _mm512_mul_ps(_mm512_loadu_ps(gc + i), vinv);
    const __m512 s = _mm512_mul_ps(_mm512_loadu_ps(gs + i), vinv);
    __m512 sum = zero;
    for (size_t k = 0; k < m; ++k) {
      const __m512 bx = _mm512_set1_ps(ex[k]), by = _mm512_set1_ps(ey[k]);
      const __m512 px = _mm512_fnmadd_ps(s, by, _mm512_fmadd_ps(c, bx, x));
      const __m512 py = _mm512_fmadd_ps(c, by, _mm512_fmadd_ps(s, bx, y));
      const __mmask16 in =
          _mm512_cmp_ps_mask(px, zero, _CMP_GE_OQ) & _mm512_cmp_ps_mask(py, zero, _CMP_GE_OQ) &
          _mm512_cmp_ps_mask(px, vw, _CMP_LT_OQ) & _mm512_cmp_ps_mask(py, vh, _CMP_LT_OQ);
      const __m512i cell =
          _mm512_add_epi32(_mm512_mullo_epi32(_mm512_maskz_cvttps_epi32(in, py), vwidth),
                           _mm512_maskz_cvttps_epi32(in, px));
      sum = _mm512_add_ps(sum, _mm512_mask_i32gather_ps(voff, in, cell, table, 4));
    }
    alignas(64) float lanes[16];
    _mm512_store_ps(lanes, sum);
    for (int j = 0; j < 16; ++j) out[i + j] = lanes[j];
  }
#endif
  for (; i < n; ++i) {
    const float x = gx[i] * inv, y = gy[i] * inv;
    const float c = gc[i] * inv, s = gs[i] * inv;
    float sum = 0.0f;
    for (size_t k = 0; k < m; ++k) {
      const float px = EndpointX(x, c, s, ex[k], ey[k]);
      const float py = EndpointY(y, c, s, ex[k], ey[k]);
      if (px >= 0.0f && py >= 0.0f && px < w && py < h) {
        sum += table[static_cast<int>(py) * width + static_cast<int>(px)];
      } else {
        sum += off;
      }
    }
    out[i] = sum;
  }
}

void LikelihoodField::ScanLogLikelihoodGridBeamSkip(const float* gx, const float* gy,
                                                    const float* gc, const float* gs, size_t n,
                                                    const PreparedScan& scan,
                                                    std::vector<float>* scratch,
                                                    double* out) const {
  const size_t m = scan.end_x.size();
  scratch->resize(n * m);
  float* ll = scratch->data();
  std::vector<size_t> fits(m, 0);
  const float inv = inv_resolution_;
  const float w = static_cast<float>(width_), h = static_cast<float>(height_);
  for (size_t i = 0; i < n; ++i) {
    const float x = gx[i] * inv, y = gy[i] * inv;
    const float c = gc[i] * inv, s = gs[i] * inv;
    for (size_t k = 0; k < m; ++k) {
      const float px = x + c * scan.end_x[k] - s * scan.end_y[k];
      const float py = y + s * scan.end_x[k] + c * scan.end_y[k];
      const float v = px >= 0.0f && py >= 0.0f && px < w && py < h
                          ? table_[static_cast<int>(py) * width_ + static_cast<int>(px)]
                          : log_off_map_;
      ll[i * m + k] = v;
      fits[k] += v >= log_fits_;
    }
  }
  std::vector<char> use(m, 1);
  size_t dropped = 0;
  for (size_t k = 0; k < m; ++k) {
    if (static_cast<double>(fits[k]) < options_.beam_skip_threshold * static_cast<double>(n)) {
      use[k] = 0;
      ++dropped;
    }
  }
  if (static_cast<double>(dropped) > options_.beam_skip_error_threshold * static_cast<double>(m)) {
    std::fill(use.begin(), use.end(), 1);
  }
  for (size_t i = 0; i < n; ++i) {
    float sum = 0.0f;
    for (size_t k = 0; k < m; ++k) {
      if (use[k]) sum += ll[i * m + k];
    }
    out[i] = sum;
  }
}

double BeamModelScanLogLikelihood(const RayCaster& caster, const Pose2D& pose,
                                  const PreparedScan& scan, const SensorModelOptions& options) {
  const Pose2D sensor = pose * scan.mount;
  const Eigen::Vector2d origin = sensor.translation();
  double sum = 0.0;
  for (size_t k = 0; k < scan.range.size(); ++k) {
    // scan.angle already includes the mount's rotation.
    const double a = pose.theta + scan.angle[k];
    const double z_star = caster.CastDir(origin, std::cos(a), std::sin(a), scan.max_range);
    const double z = scan.range[k] >= static_cast<float>(scan.max_range)
                         ? scan.max_range
                         : static_cast<double>(scan.range[k]);
    sum += std::log(BeamModelProbability(z, z_star, options, scan.max_range));
  }
  return sum;
}

}  // namespace annloc
