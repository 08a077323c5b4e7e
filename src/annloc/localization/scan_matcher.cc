#include "annloc/localization/scan_matcher.h"

#include <algorithm>
#include <cmath>

#include "Eigen/Dense"
#include "annloc/common/error.h"
#include "annloc/localization/sensor_model.h"

namespace annloc {

void ScanMatcherOptions::Validate() const {
  Require(iterations >= 0, "scan_matcher.iterations: must be >= 0");
  Require(std::isfinite(gate_first_m) && gate_first_m > 0,
          "scan_matcher.gate_first_m: must be > 0");
  Require(std::isfinite(gate_last_m) && gate_last_m > 0 && gate_last_m <= gate_first_m,
          "scan_matcher.gate_last_m: must be in (0, gate_first_m]");
  Require(max_beams >= 1, "scan_matcher.max_beams: must be >= 1");
  Require(std::isfinite(max_range_m) && max_range_m > 0, "scan_matcher.max_range_m: must be > 0");
  Require(std::isfinite(max_shift_m) && max_shift_m > 0, "scan_matcher.max_shift_m: must be > 0");
  Require(std::isfinite(max_turn_rad) && max_turn_rad > 0,
          "scan_matcher.max_turn_rad: must be > 0");
  Require(std::isfinite(min_inliers) && min_inliers >= 0 && min_inliers <= 1,
          "scan_matcher.min_inliers: must be in [0, 1]");
}

ScanMatcher::ScanMatcher(const OccupancyGrid& grid, const LaserOptions& laser,
                         ScanMatcherOptions options)
    : options_(options),
      laser_(laser),
      distance_(grid, options.gate_first_m + 2 * grid.resolution()),
      origin_(grid.origin()),
      resolution_(grid.resolution()) {
  options_.Validate();
  laser_.Validate();
  beams_ = EvenBeamSubset(laser_.beams, options_.max_beams);
  for (int b : beams_) {
    const double a = laser_.mount.theta + laser_.BeamAngle(b);
    cos_.push_back(static_cast<float>(std::cos(a)));
    sin_.push_back(static_cast<float>(std::sin(a)));
  }
}

double ScanMatcher::WallDistance(double x, double y, double* dx, double* dy) const {
  const double c = std::cos(origin_.theta), s = std::sin(origin_.theta);
  const double px = x - origin_.x, py = y - origin_.y;
  // Cell units, measured from the centre of cell (0, 0).
  const double u = (c * px + s * py) / resolution_ - 0.5;
  const double v = (-s * px + c * py) / resolution_ - 0.5;
  const double cap = options_.gate_first_m;
  // Far outside the grid (or not finite): the cap, no pull.
  if (!(u > -2 && v > -2 && u < distance_.width() + 1 && v < distance_.height() + 1)) {
    if (dx) *dx = 0;
    if (dy) *dy = 0;
    return cap;
  }
  const int i = static_cast<int>(std::floor(u)), j = static_cast<int>(std::floor(v));
  const double fu = u - i, fv = v - j;
  const double v00 = distance_.At({i, j}), v10 = distance_.At({i + 1, j});
  const double v01 = distance_.At({i, j + 1}), v11 = distance_.At({i + 1, j + 1});
  const double d = (1 - fv) * ((1 - fu) * v00 + fu * v10) + fv * ((1 - fu) * v01 + fu * v11);
  if (dx || dy) {
    // Gradient in the grid frame (per m), turned into the map frame.
    const double gu = ((1 - fv) * (v10 - v00) + fv * (v11 - v01)) / resolution_;
    const double gv = ((1 - fu) * (v01 - v00) + fu * (v11 - v10)) / resolution_;
    if (dx) *dx = c * gu - s * gv;
    if (dy) *dy = s * gu + c * gv;
  }
  return std::min(d, cap);
}

ScanMatch ScanMatcher::Refine(const Pose2D& start, std::span<const float> ranges) const {
  Require(static_cast<int>(ranges.size()) == laser_.beams,
          "scan matcher: scan has " + std::to_string(ranges.size()) + " beams, expected " +
              std::to_string(laser_.beams));
  ScanMatch out;
  out.pose = start;
  // Endpoints in the robot frame.
  std::vector<double> ex, ey;
  const double far = std::min(options_.max_range_m, laser_.max_range);
  for (size_t k = 0; k < beams_.size(); ++k) {
    const double r = ranges[static_cast<size_t>(beams_[k])];
    if (!std::isfinite(r) || r <= laser_.min_range || r >= far || r >= laser_.max_range) continue;
    ex.push_back(laser_.mount.x + r * cos_[k]);
    ey.push_back(laser_.mount.y + r * sin_[k]);
  }
  const size_t n = ex.size();
  if (n == 0 || options_.iterations == 0) return out;

  // Cost at 'p' with outliers beyond 'gate' counted as the gate.
  const auto cost = [&](const Pose2D& p, double gate) {
    const double c = std::cos(p.theta), s = std::sin(p.theta);
    double sum = 0;
    for (size_t i = 0; i < n; ++i) {
      const double d =
          std::min(gate, WallDistance(p.x + c * ex[i] - s * ey[i], p.y + s * ex[i] + c * ey[i]));
      sum += d * d;
    }
    return sum;
  };
  Pose2D pose = start;
  const int iters = options_.iterations;
  const double ratio = options_.gate_last_m / options_.gate_first_m;
  for (int it = 0; it < iters; ++it) {
    const double gate =
        options_.gate_first_m * (iters > 1 ? std::pow(ratio, it / double(iters - 1)) : ratio);
    const double c = std::cos(pose.theta), s = std::sin(pose.theta);
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    int used = 0;
    for (size_t i = 0; i < n; ++i) {
      const double sx = c * ex[i] - s * ey[i], sy = s * ex[i] + c * ey[i];
      double gx = 0, gy = 0;
      const double d = WallDistance(pose.x + sx, pose.y + sy, &gx, &gy);
      if (d >= gate) continue;
      const Eigen::Vector3d jac(gx, gy, -gx * sy + gy * sx);
      h += jac * jac.transpose();
      g += jac * d;
      ++used;
    }
    if (used < 3) break;
    // A little Levenberg damping keeps a step along a corridor bounded.
    h.diagonal() += 1e-3 * h.diagonal().cwiseMax(1e-9) + Eigen::Vector3d::Constant(1e-9);
    const Eigen::Vector3d step = -h.ldlt().solve(g);
    if (!step.allFinite()) break;
    const double before = cost(pose, gate);
    double scale = 1.0;
    for (int tries = 0; tries < 4; ++tries, scale *= 0.5) {
      const Pose2D trial{pose.x + scale * step.x(), pose.y + scale * step.y(),
                         NormalizeAngle(pose.theta + scale * step.z())};
      if (cost(trial, gate) < before) {
        pose = trial;
        break;
      }
    }
  }
  // Share of returns on a wall at the refined pose.
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  int in = 0;
  for (size_t i = 0; i < n; ++i) {
    if (WallDistance(pose.x + c * ex[i] - s * ey[i], pose.y + s * ex[i] + c * ey[i]) <
        options_.gate_last_m) {
      ++in;
    }
  }
  const double inliers = static_cast<double>(in) / static_cast<double>(n);
  const bool near = annloc::Distance(pose, start) <= options_.max_shift_m &&
                    std::abs(NormalizeAngle(pose.theta - start.theta)) <= options_.max_turn_rad;
  if (near && inliers >= options_.min_inliers) {
    out.pose = pose;
    out.accepted = true;
    out.inliers = inliers;
  } else {
    out.inliers = 0;
    const double c0 = std::cos(start.theta), s0 = std::sin(start.theta);
    int in0 = 0;
    for (size_t i = 0; i < n; ++i) {
      if (WallDistance(start.x + c0 * ex[i] - s0 * ey[i], start.y + s0 * ex[i] + c0 * ey[i]) <
          options_.gate_last_m) {
        ++in0;
      }
    }
    out.inliers = static_cast<double>(in0) / static_cast<double>(n);
  }
  return out;
}

}  // namespace annloc
