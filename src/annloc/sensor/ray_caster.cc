#include "annloc/sensor/ray_caster.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "annloc/world/distance_map.h"

namespace annloc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Jump only from cells whose clearance is at least this many cells. A jump
// costs a dependent chain (position, cell, load), a mispredicted branch and a
// new column set-up, about as much as walking 30 to 40 columns of
// WalkColumns, so it pays only in large open spaces (e.g. a hall mapped at
// 2 cm); office-sized maps walk every column (bench/raycast_bench.cc).
constexpr double kMinJumpCells = 64.0;
// Safety margin subtracted from every jump (cells). It dominates the float
// rounding of the stored clearance (< 1e-4 cells below 4096 cells) and of the
// ray arithmetic (~1e-12 cells), so a jump always ends strictly outside every
// blocking cell, never on a corner shared with one.
constexpr double kJumpMarginCells = 1.0 / 64;
constexpr uint16_t kMaxClearanceCode = 0x7ffe;
// Stored cell value (clearance << 1) from which a jump is taken.
constexpr uint16_t kMinJumpCode = static_cast<uint16_t>(2 * 8 * kMinJumpCells);

// Fixed-point fraction bits of the minor-axis coordinate in WalkColumns:
// integer parts up to 2^19 cells fit an int64, and the slope's rounding
// (< 2^-44 cells per column) stays below 4e-9 cells over 65536 columns.
constexpr int kFixedBits = 44;
constexpr double kFixedOne = static_cast<double>(int64_t{1} << kFixedBits);

// The cell traversal organised by columns of the major axis a (the axis
// along which |u| is larger; b is the other one). Each column a of the
// padded grid is entered through its a-face in cell (a, b_in) and, since
// |db/da| <= 1, leaves it in (a, b_out) with b_out - b_in in {-1, 0, 1}:
// the same cells, in the same order, as the Amanatides-Woo traversal (up to
// the order of the two cells at an exact corner). The minor coordinate at
// each column's exit face is an exact integer sum in fixed point, so the
// loop carries only integer additions and no data-dependent branch; the hit
// distance is then computed once, in double, from the face the ray entered
// the blocking cell through. With kSkip, a cell whose clearance code is at
// least 'jump_code' is left by a jump along the ray (see the class comment).
template <bool kSkip>
double WalkColumns(const uint16_t* cells, ptrdiff_t pitch, int w, int h, double px, double py,
                   double ux, double uy, double t_max, double max_range, double resolution,
                   uint16_t outside, uint16_t jump_code, double clearance_scale, double margin) {
  if (!(px >= 0 && py >= 0 && px < w && py < h)) return max_range;
  const bool x_major = std::abs(ux) >= std::abs(uy);
  const double pa = x_major ? px : py, pb = x_major ? py : px;
  const double ua = x_major ? ux : uy, ub = x_major ? uy : ux;
  const ptrdiff_t stride_a = x_major ? 1 : pitch;
  const ptrdiff_t stride_b = x_major ? pitch : 1;
  int a = static_cast<int>(pa);
  int64_t bc = static_cast<int64_t>(pb);
  auto padded = [&](int64_t ca, int64_t cb) {
    return static_cast<size_t>((cb + 1) * stride_b + (ca + 1) * stride_a);
  };
  size_t idx = padded(a, bc);
  if (!(std::abs(ua) > 0 && std::isfinite(ua) && std::abs(ub) <= std::abs(ua))) {
    // Zero, infinite or NaN direction: the ray never leaves its cell.
    return (cells[idx] & 1u) && cells[idx] != outside ? 0.0 : max_range;
  }
  const int sa = ua > 0 ? 1 : -1;
  const double inv_ua = 1.0 / ua;
  const double slope = ub * inv_ua;  // |slope| <= 1
  // Change of the minor coordinate per column stepped (columns go along sa).
  const int64_t step_fixed = std::clamp(static_cast<int64_t>(sa * slope * kFixedOne),
                                        -(int64_t{1} << kFixedBits), int64_t{1} << kFixedBits);
  // The last column reached within t_max, at most the border column.
  const double a_lim = sa > 0 ? (x_major ? w : h) : -1.0;
  double a_end = pa + t_max * ua;
  if (!(sa > 0 ? a_end < a_lim : a_end > a_lim)) a_end = a_lim;
  const int last = static_cast<int>(std::floor(a_end));
  const ptrdiff_t step_a = sa * stride_a;
  const double exit_offset = sa > 0 ? 1.0 : 0.0;
  // Minor coordinate (fixed point) where the ray leaves column 'col',
  // clamped so that its cell is within one of 'b_cell'.
  auto exit_b = [&](int col, int64_t b_cell) {
    const int64_t v = static_cast<int64_t>((pb + (col + exit_offset - pa) * slope) * kFixedOne);
    constexpr int64_t kOne = int64_t{1} << kFixedBits;
    return std::clamp(v, (b_cell - 1) * kOne, (b_cell + 2) * kOne - 1);
  };
  int remaining = (last - a) * sa + 1;
  int64_t bq = exit_b(a, bc);
  for (;;) {
    const int64_t bn = bq >> kFixedBits;
    const size_t idx_out = idx + static_cast<ptrdiff_t>(bn - bc) * stride_b;
    const uint16_t v_in = cells[idx];
    const uint16_t v_out = cells[idx_out];
    if ((v_in | v_out) & 1u) {
      double t;
      uint16_t v;
      if (v_in & 1u) {  // Entered through the a-face (or the ray starts here).
        v = v_in;
        t = std::max(0.0, (a + (sa > 0 ? 0.0 : 1.0) - pa) * inv_ua);
      } else {  // Entered through the b-face (bn != bc here).
        v = v_out;
        t = (static_cast<double>(bn) + (bn > bc ? 0.0 : 1.0) - pb) / ub;
      }
      if (v == outside || t > t_max) return max_range;
      return t * resolution;
    }
    if constexpr (kSkip) {
      if (v_out >= jump_code) {
        // The ray's exit point of this column lies in the closed cell
        // (a, bn): jump from there while the clearance allows.
        double t = (a + exit_offset - pa) * inv_ua;
        uint16_t v = v_out;
        double qa, qb;
        int ca;
        int64_t cb;
        do {
          t += (v >> 1) * clearance_scale - margin;
          if (t > t_max) return max_range;
          qa = pa + t * ua;
          qb = pb + t * ub;
          if (!(qa >= 0 && qb >= 0 && qa < (x_major ? w : h) && qb < (x_major ? h : w))) {
            return max_range;
          }
          ca = static_cast<int>(qa);
          cb = static_cast<int64_t>(qb);
          v = cells[padded(ca, cb)];
        } while (v >= jump_code);
        a = ca;
        bc = cb;
        idx = padded(a, bc);
        remaining = (last - a) * sa + 1;
        if (remaining <= 0) return max_range;
        bq = exit_b(a, bc);
        continue;
      }
    }
    if (--remaining == 0) return max_range;
    idx = idx_out + step_a;
    bc = bn;
    bq += step_fixed;
    a += sa;
  }
}

}  // namespace

RayCaster::RayCaster(const OccupancyGrid& grid, RayCasterOptions options)
    : grid_(grid),
      options_(options),
      cos_origin_(std::cos(grid.origin().theta)),
      sin_origin_(std::sin(grid.origin().theta)),
      inv_resolution_(1.0 / grid.resolution()) {
  const int w = grid.width(), h = grid.height();
  const auto& st = grid.states();
  std::vector<uint8_t> blocking(st.size());
  for (size_t i = 0; i < st.size(); ++i) {
    blocking[i] = st[i] == CellState::kOccupied ||
                  (options_.unknown_is_occupied && st[i] == CellState::kUnknown);
  }
  padded_width_ = w + 2;
  cells_.assign(static_cast<size_t>(w + 2) * (h + 2), kOutside);
  if (st.empty()) return;
  // Dilate the blocking cells by one cell (3x3): the distance transform of
  // the dilated set at cell c is the clearance of the closed cell c.
  std::vector<uint8_t> dilated(st.size(), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!blocking[static_cast<size_t>(y) * w + x]) continue;
      for (int yy = std::max(0, y - 1); yy <= std::min(h - 1, y + 1); ++yy) {
        for (int xx = std::max(0, x - 1); xx <= std::min(w - 1, x + 1); ++xx) {
          dilated[static_cast<size_t>(yy) * w + xx] = 1;
        }
      }
    }
  }
  const std::vector<float> sq = SquaredDistanceTransform(dilated, w, h);
  padded_width_ = w + 2;
  cells_.assign(static_cast<size_t>(w + 2) * (h + 2), kOutside);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      const double r = std::sqrt(static_cast<double>(sq[i]));  // cells, maybe inf
      const double code =
          std::floor(std::min(r * kClearanceScale, static_cast<double>(kMaxClearanceCode)));
      cells_[Padded(x, y)] =
          static_cast<uint16_t>((static_cast<unsigned>(code) << 1) | (blocking[i] ? 1u : 0u));
    }
  }
}

double RayCaster::Cast(const Eigen::Vector2d& origin, double angle, double max_range) const {
  return CastDir(origin, std::cos(angle), std::sin(angle), max_range);
}

double RayCaster::CastDir(const Eigen::Vector2d& origin, double dx, double dy,
                          double max_range) const {
  const Pose2D& o = grid_.origin();
  const double c = cos_origin_, s = sin_origin_;
  // Origin and direction in cell units of the grid frame.
  const double px = (c * (origin.x() - o.x) + s * (origin.y() - o.y)) * inv_resolution_;
  const double py = (-s * (origin.x() - o.x) + c * (origin.y() - o.y)) * inv_resolution_;
  const double ux = c * dx + s * dy;
  const double uy = -s * dx + c * dy;
  const double t_max = max_range * inv_resolution_;
  const auto walk = [this](double px_, double py_, double ux_, double uy_, double t_max_,
                           double max_range_) {
    const uint16_t* cells = cells_.data();
    const int w = grid_.width(), h = grid_.height();
    return options_.skip_free_space
               ? WalkColumns<true>(cells, padded_width_, w, h, px_, py_, ux_, uy_, t_max_,
                                   max_range_, grid_.resolution(), kOutside, kMinJumpCode,
                                   1.0 / kClearanceScale, kJumpMarginCells)
               : WalkColumns<false>(cells, padded_width_, w, h, px_, py_, ux_, uy_, t_max_,
                                    max_range_, grid_.resolution(), kOutside, kMinJumpCode,
                                    1.0 / kClearanceScale, kJumpMarginCells);
  };
  return walk(px, py, ux, uy, t_max, max_range);
}

void RayCaster::CastFan(const Eigen::Vector2d& origin, double heading, const double* cos_beam,
                        const double* sin_beam, int n, double max_range, double* out) const {
  const Pose2D& o = grid_.origin();
  const double c = cos_origin_, s = sin_origin_;
  const double px = (c * (origin.x() - o.x) + s * (origin.y() - o.y)) * inv_resolution_;
  const double py = (-s * (origin.x() - o.x) + c * (origin.y() - o.y)) * inv_resolution_;
  const double t_max = max_range * inv_resolution_;
  const auto walk = [this](double px_, double py_, double ux_, double uy_, double t_max_,
                           double max_range_) {
    const uint16_t* cells = cells_.data();
    const int w = grid_.width(), h = grid_.height();
    return options_.skip_free_space
               ? WalkColumns<true>(cells, padded_width_, w, h, px_, py_, ux_, uy_, t_max_,
                                   max_range_, grid_.resolution(), kOutside, kMinJumpCode,
                                   1.0 / kClearanceScale, kJumpMarginCells)
               : WalkColumns<false>(cells, padded_width_, w, h, px_, py_, ux_, uy_, t_max_,
                                    max_range_, grid_.resolution(), kOutside, kMinJumpCode,
                                    1.0 / kClearanceScale, kJumpMarginCells);
  };
  // Beam directions rotated straight into the grid frame.
  const double ch = std::cos(heading - o.theta), sh = std::sin(heading - o.theta);
  for (int i = 0; i < n; ++i) {
    const double ux = ch * cos_beam[i] - sh * sin_beam[i];
    const double uy = sh * cos_beam[i] + ch * sin_beam[i];
    out[i] = walk(px, py, ux, uy, t_max, max_range);
  }
}

double RayCaster::CastDirTraversal(const Eigen::Vector2d& origin, double dx, double dy,
                                   double max_range) const {
  const Pose2D& o = grid_.origin();
  const double c = cos_origin_, s = sin_origin_;
  const double px = (c * (origin.x() - o.x) + s * (origin.y() - o.y)) * inv_resolution_;
  const double py = (-s * (origin.x() - o.x) + c * (origin.y() - o.y)) * inv_resolution_;
  return Traverse<false>(px, py, c * dx + s * dy, -s * dx + c * dy, max_range * inv_resolution_,
                         max_range);
}

template <bool kSkip>
double RayCaster::Traverse(double px, double py, double ux, double uy, double t_max,
                           double max_range) const {
  const int w = grid_.width(), h = grid_.height();
  // Also rejects NaN coordinates before any conversion to int.
  if (!(px >= 0 && py >= 0 && px < w && py < h)) return max_range;
  int cx = static_cast<int>(px);
  int cy = static_cast<int>(py);
  const ptrdiff_t step_x = ux > 0 ? 1 : -1;
  const ptrdiff_t step_y = uy > 0 ? padded_width_ : -static_cast<ptrdiff_t>(padded_width_);
  const double dt_x = ux != 0 ? std::abs(1.0 / ux) : kInf;
  const double dt_y = uy != 0 ? std::abs(1.0 / uy) : kInf;
  // Ray parameter (cells) of the next vertical / horizontal cell boundary
  // out of cell (x, y), always measured from (px, py).
  const double bx = ux > 0 ? 1.0 : 0.0, by = uy > 0 ? 1.0 : 0.0;
  const double sx = ux > 0 ? 1.0 : -1.0, sy = uy > 0 ? 1.0 : -1.0;
  auto boundary_x = [&](int x) { return ux != 0 ? (x + bx - px) * sx * dt_x : kInf; };
  auto boundary_y = [&](int y) { return uy != 0 ? (y + by - py) * sy * dt_y : kInf; };
  double next_x = boundary_x(cx);
  double next_y = boundary_y(cy);
  const uint16_t* cells = cells_.data();
  size_t idx = Padded(cx, cy);
  // 't' is a ray parameter at which the ray is in cell 'idx': its entry face
  // after a traversal step, or an interior point after a jump.
  double t = 0.0;
  uint16_t v = cells[idx];
  for (;;) {
    if constexpr (kSkip) {
      // March through open space: each jump stays strictly outside every
      // blocking cell (see the class comment).
      if (v >= kMinJumpCode && v != kOutside) {
        do {
          t += (v >> 1) * (1.0 / kClearanceScale) - kJumpMarginCells;
          if (t > t_max) return max_range;
          const double qx = px + t * ux, qy = py + t * uy;
          if (!(qx >= 0 && qy >= 0 && qx < w && qy < h)) return max_range;
          cx = static_cast<int>(qx);
          cy = static_cast<int>(qy);
          idx = Padded(cx, cy);
          v = cells[idx];
        } while (v >= kMinJumpCode && v != kOutside);
        next_x = boundary_x(cx);
        next_y = boundary_y(cy);
      }
    }
    if (v & 1u) break;
    // One Amanatides-Woo step, written so that the compiler can use
    // conditional moves instead of an unpredictable branch.
    const bool along_x = next_x < next_y;
    // Never step backwards: after a jump that lands a rounding error across a
    // cell boundary the next boundary can lie behind 't', and a ray starting
    // on a boundary with a direction a hair off an axis would then jump from
    // the same place forever.
    t = std::max(t, along_x ? next_x : next_y);
    if (t > t_max) return max_range;
    next_x += along_x ? dt_x : 0.0;
    next_y += along_x ? 0.0 : dt_y;
    idx += along_x ? step_x : step_y;
    v = cells[idx];
  }
  if (v == kOutside) return max_range;
  return t * grid_.resolution();
}

}  // namespace annloc
