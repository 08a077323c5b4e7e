#include "annloc/localization/particle_filter.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "annloc/common/error.h"

namespace annloc {
namespace {

constexpr uint64_t kEmpty = ~uint64_t{0};
constexpr int64_t kOffset = int64_t{1} << 20;
constexpr uint64_t kMask = (uint64_t{1} << 21) - 1;

uint64_t Pack(int64_t ix, int64_t iy, int64_t it) {
  return (static_cast<uint64_t>(ix + kOffset) & kMask) << 42 |
         (static_cast<uint64_t>(iy + kOffset) & kMask) << 21 | (static_cast<uint64_t>(it) & kMask);
}

uint64_t Hash(uint64_t k) {
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdULL;
  k ^= k >> 33;
  return k;
}

int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

}  // namespace

void LowVarianceResample(const std::vector<double>& weights, size_t m, Rng& rng,
                         std::vector<uint32_t>* out) {
  Require(!weights.empty(), "resample: no particles");
  double total = 0.0;
  for (double w : weights) total += w;
  Require(std::isfinite(total) && total > 0, "resample: weights must sum to > 0");
  out->resize(m);
  if (m == 0) return;
  const double step = total / static_cast<double>(m);
  const double r = Uniform(rng, 0.0, step);
  double c = weights[0];
  size_t i = 0;
  const size_t last = weights.size() - 1;
  for (size_t j = 0; j < m; ++j) {
    const double u = r + static_cast<double>(j) * step;
    while (u >= c && i < last) c += weights[++i];
    (*out)[j] = static_cast<uint32_t>(i);
  }
}

size_t KldBound(size_t k, double epsilon, double z) {
  if (k <= 1) return 0;
  const double km1 = static_cast<double>(k - 1);
  const double b = 2.0 / (9.0 * km1);
  const double x = 1.0 - b + std::sqrt(b) * z;
  return static_cast<size_t>(std::ceil(km1 / (2.0 * epsilon) * x * x * x));
}

PoseBinSet::PoseBinSet(double bin_xy, double bin_theta) {
  Require(std::isfinite(bin_xy) && bin_xy > 0, "kld: 'bin_xy' must be > 0");
  Require(std::isfinite(bin_theta) && bin_theta > 0 && bin_theta <= 2 * kPi,
          "kld: 'bin_theta' must be in (0, 360] degrees");
  inv_xy_ = 1.0 / bin_xy;
  bins_theta_ = std::max(1, static_cast<int>(std::lround(2 * kPi / bin_theta)));
  Reserve(1024);
}

void PoseBinSet::Reserve(size_t n) {
  size_t cap = 16;
  while (cap < 2 * n) cap *= 2;
  if (cap <= keys_.size()) return;
  std::vector<uint64_t> old_keys;
  std::vector<uint32_t> old_stamps;
  old_keys.swap(keys_);
  old_stamps.swap(stamps_);
  keys_.assign(cap, kEmpty);
  stamps_.assign(cap, 0);
  const uint32_t old_stamp = stamp_;
  stamp_ = 1;
  size_ = 0;
  for (size_t i = 0; i < old_keys.size(); ++i) {
    if (old_stamps[i] != old_stamp) continue;
    size_t h = Hash(old_keys[i]) & (cap - 1);
    while (stamps_[h] == stamp_) h = (h + 1) & (cap - 1);
    keys_[h] = old_keys[i];
    stamps_[h] = stamp_;
    ++size_;
  }
}

void PoseBinSet::Clear() {
  size_ = 0;
  if (++stamp_ == 0) {  // Wrapped: reset the stamps once every 2^32 clears.
    std::fill(stamps_.begin(), stamps_.end(), 0);
    stamp_ = 1;
  }
}

void PoseBinSet::Grow() { Reserve(keys_.size()); }

uint64_t PoseBinSet::Key(double x, double y, double theta) const {
  const int64_t ix = static_cast<int64_t>(std::floor(x * inv_xy_));
  const int64_t iy = static_cast<int64_t>(std::floor(y * inv_xy_));
  int64_t it =
      static_cast<int64_t>(std::floor((NormalizeAngle(theta) + kPi) / (2 * kPi) * bins_theta_));
  it = std::clamp<int64_t>(it, 0, bins_theta_ - 1);
  return Pack(ix, iy, it);
}

bool PoseBinSet::Insert(double x, double y, double theta) {
  if (2 * (size_ + 1) > keys_.size()) Grow();
  const uint64_t key = Key(x, y, theta);
  const size_t mask = keys_.size() - 1;
  size_t h = Hash(key) & mask;
  while (stamps_[h] == stamp_) {
    if (keys_[h] == key) return false;
    h = (h + 1) & mask;
  }
  keys_[h] = key;
  stamps_[h] = stamp_;
  ++size_;
  return true;
}

std::vector<int> ClusterPoses(const std::vector<Pose2D>& poses, const PoseBinSet& bins,
                              int* count) {
  const size_t n = poses.size();
  std::vector<uint64_t> key(n);
  for (size_t i = 0; i < n; ++i) {
    key[i] = bins.Key(poses[i].x, poses[i].y, poses[i].theta);
  }
  std::vector<uint64_t> unique = key;
  std::sort(unique.begin(), unique.end());
  unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
  const int nb = static_cast<int>(unique.size());
  std::vector<int> parent(nb);
  std::iota(parent.begin(), parent.end(), 0);
  const int64_t nt = bins.bins_theta();
  for (int b = 0; b < nb; ++b) {
    const int64_t ix = static_cast<int64_t>(unique[b] >> 42 & kMask) - kOffset;
    const int64_t iy = static_cast<int64_t>(unique[b] >> 21 & kMask) - kOffset;
    const int64_t it = static_cast<int64_t>(unique[b] & kMask);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dt = -1; dt <= 1; ++dt) {
          if (dx == 0 && dy == 0 && dt == 0) continue;
          const uint64_t k = Pack(ix + dx, iy + dy, ((it + dt) % nt + nt) % nt);
          auto pos = std::lower_bound(unique.begin(), unique.end(), k);
          if (pos == unique.end() || *pos != k) continue;
          const int a = Find(parent, b);
          const int c = Find(parent, static_cast<int>(pos - unique.begin()));
          if (a != c) parent[std::max(a, c)] = std::min(a, c);
        }
      }
    }
  }
  std::vector<int> label(nb, -1);
  int next = 0;
  for (int b = 0; b < nb; ++b) {
    const int r = Find(parent, b);
    if (label[r] < 0) label[r] = next++;
    label[b] = label[r];
  }
  std::vector<int> out(n);
  for (size_t i = 0; i < n; ++i) {
    const int b =
        static_cast<int>(std::lower_bound(unique.begin(), unique.end(), key[i]) - unique.begin());
    out[i] = label[b];
  }
  *count = next;
  return out;
}

}  // namespace annloc
