#include "annloc/world/distance_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "annloc/common/error.h"

namespace annloc {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// One-dimensional squared distance transform of the sampled function f[0..n)
// (Felzenszwalb & Huttenlocher 2012, algorithm DT(f)): d[q] = min_p (q-p)^2 +
// f[p]. 'v' and 'z' are scratch of n and n + 1 entries. Sites with f = inf
// are skipped, so all-infinite input yields all-infinite output.
void Transform1D(const float* f, int n, float* d, int* v, double* z) {
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (!std::isfinite(f[q])) continue;
    const double fq = static_cast<double>(f[q]) + static_cast<double>(q) * q;
    double s = 0.0;
    while (k >= 0) {
      const int p = v[k];
      const double fp = static_cast<double>(f[p]) + static_cast<double>(p) * p;
      // Intersection of the parabolas rooted at p and q.
      s = (fq - fp) / (2.0 * (q - p));
      if (s > z[k]) break;
      --k;
    }
    ++k;
    v[k] = q;
    z[k] = k == 0 ? -std::numeric_limits<double>::infinity() : s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  if (k < 0) {
    std::fill(d, d + n, kInf);
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < q) ++j;
    const double dq = q - v[j];
    d[q] = static_cast<float>(dq * dq + f[v[j]]);
  }
}

}  // namespace

std::vector<float> SquaredDistanceTransform(const std::vector<uint8_t>& is_source, int width,
                                            int height) {
  const size_t n = static_cast<size_t>(width) * height;
  Require(width > 0 && height > 0 && is_source.size() == n,
          "distance transform: image size mismatch");
  std::vector<float> out(n);
  const int len = std::max(width, height);
  std::vector<float> f(len), d(len);
  std::vector<int> v(len);
  std::vector<double> z(len + 1);
  // Columns: along y, from the binary image.
  for (int x = 0; x < width; ++x) {
    for (int y = 0; y < height; ++y) {
      f[y] = is_source[static_cast<size_t>(y) * width + x] ? 0.0f : kInf;
    }
    Transform1D(f.data(), height, d.data(), v.data(), z.data());
    for (int y = 0; y < height; ++y) out[static_cast<size_t>(y) * width + x] = d[y];
  }
  // Rows: along x, from the column result (in place through the scratch).
  for (int y = 0; y < height; ++y) {
    float* row = out.data() + static_cast<size_t>(y) * width;
    std::copy(row, row + width, f.begin());
    Transform1D(f.data(), width, row, v.data(), z.data());
  }
  return out;
}

DistanceMap::DistanceMap(const OccupancyGrid& grid, double max_distance_m, bool unknown_is_occupied)
    : width_(grid.width()),
      height_(grid.height()),
      resolution_(grid.resolution()),
      origin_(grid.origin()),
      max_distance_(max_distance_m) {
  Require(std::isfinite(max_distance_m) && max_distance_m > 0,
          "distance map: max distance must be a positive number of metres, got " +
              std::to_string(max_distance_m));
  if (grid.empty()) return;
  const auto& st = grid.states();
  std::vector<uint8_t> src(st.size());
  for (size_t i = 0; i < st.size(); ++i) src[i] = st[i] == CellState::kOccupied;
  if (unknown_is_occupied) {
    // The unknown region's surface: unknown cells with a known 8-neighbour
    // (cells outside the grid count as unknown).
    auto known = [&](int x, int y) {
      return x >= 0 && y >= 0 && x < width_ && y < height_ &&
             st[static_cast<size_t>(y) * width_ + x] != CellState::kUnknown;
    };
    for (int y = 0; y < height_; ++y) {
      for (int x = 0; x < width_; ++x) {
        const size_t i = static_cast<size_t>(y) * width_ + x;
        if (st[i] != CellState::kUnknown) continue;
        bool surface = false;
        for (int dy = -1; dy <= 1 && !surface; ++dy) {
          for (int dx = -1; dx <= 1 && !surface; ++dx) surface = known(x + dx, y + dy);
        }
        src[i] = surface ? 1 : 0;
      }
    }
  }
  data_ = SquaredDistanceTransform(src, width_, height_);
  const float cap = static_cast<float>(max_distance_m);
  for (float& x : data_) {
    // Squared cell units -> metres; the cap also absorbs +infinity.
    x = std::min(cap, static_cast<float>(std::sqrt(static_cast<double>(x)) * resolution_));
  }
}

double DistanceMap::AtPoint(const Eigen::Vector2d& p) const {
  if (data_.empty()) return max_distance_;
  const double c = std::cos(origin_.theta), s = std::sin(origin_.theta);
  const double dx = p.x() - origin_.x, dy = p.y() - origin_.y;
  const double gx = (c * dx + s * dy) / resolution_;
  const double gy = (-s * dx + c * dy) / resolution_;
  if (!(gx >= 0 && gy >= 0 && gx < width_ && gy < height_)) return max_distance_;
  return At({static_cast<int>(gx), static_cast<int>(gy)});
}

}  // namespace annloc
