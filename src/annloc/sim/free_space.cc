#include "annloc/sim/free_space.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

namespace annloc {
namespace {

constexpr double kFar = 1e18;

// One-dimensional squared distance transform of f (Felzenszwalb &
// Huttenlocher 2012, algorithm DT(f)): d[q] = min_p (q - p)^2 + f[p].
void Edt1d(const std::vector<double>& f, std::vector<double>& d, std::vector<int>& v,
           std::vector<double>& z) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int n = static_cast<int>(f.size());
  auto intersect = [&](int q, int p) {
    return ((f[q] + 1.0 * q * q) - (f[p] + 1.0 * p * p)) / (2.0 * q - 2.0 * p);
  };
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  for (int q = 1; q < n; ++q) {
    double s = intersect(q, v[k]);
    while (s <= z[k]) {
      --k;
      s = intersect(q, v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

FreeSpace::FreeSpace(const OccupancyGrid& grid)
    : grid_(&grid), width_(grid.width()), height_(grid.height()) {
  const size_t n = static_cast<size_t>(width_) * height_;
  blocking_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    blocking_[i] = grid.states()[i] != CellState::kFree;
  }
  // Squared distances between cell centres on the grid padded by one ring of
  // blocking cells (the outside of the map counts as a wall).
  const int pw = width_ + 2, ph = height_ + 2;
  std::vector<double> g(static_cast<size_t>(pw) * ph, kFar);
  for (int y = 0; y < ph; ++y) {
    for (int x = 0; x < pw; ++x) {
      const bool border = x == 0 || y == 0 || x == pw - 1 || y == ph - 1;
      if (border || blocking_[Index(x - 1, y - 1)]) {
        g[static_cast<size_t>(y) * pw + x] = 0.0;
      }
    }
  }
  const int m = std::max(pw, ph);
  std::vector<double> f(m), d(m), z(m + 1);
  std::vector<int> v(m);
  // Columns, then rows.
  f.resize(ph);
  d.resize(ph);
  for (int x = 0; x < pw; ++x) {
    for (int y = 0; y < ph; ++y) f[y] = g[static_cast<size_t>(y) * pw + x];
    Edt1d(f, d, v, z);
    for (int y = 0; y < ph; ++y) g[static_cast<size_t>(y) * pw + x] = d[y];
  }
  f.resize(pw);
  d.resize(pw);
  for (int y = 0; y < ph; ++y) {
    for (int x = 0; x < pw; ++x) f[x] = g[static_cast<size_t>(y) * pw + x];
    Edt1d(f, d, v, z);
    for (int x = 0; x < pw; ++x) g[static_cast<size_t>(y) * pw + x] = d[x];
  }
  const double res = grid.resolution();
  clearance_.resize(n);
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const double d2 = g[static_cast<size_t>(y + 1) * pw + (x + 1)];
      clearance_[Index(x, y)] =
          blocking_[Index(x, y)]
              ? 0.0f
              : static_cast<float>(std::max(0.0, std::sqrt(d2) * res - 0.5 * res));
    }
  }
}

double FreeSpace::Clearance(const CellIndex& c) const {
  if (c.x < 0 || c.y < 0 || c.x >= width_ || c.y >= height_) return 0.0;
  return clearance_[Index(c.x, c.y)];
}

double FreeSpace::ClearanceAt(const Eigen::Vector2d& p) const {
  return Clearance(grid_->WorldToCell(p));
}

bool FreeSpace::DiscIsFree(const Eigen::Vector2d& p, double radius) const {
  const double res = grid_->resolution();
  const CellIndex c = grid_->WorldToCell(p);
  // Fast path: the clearance of the cell centre, less the worst-case error of
  // the centre-based transform and the offset of p from the centre.
  const double off = (p - grid_->CellCenter(c)).norm();
  if (Clearance(c) - 0.21 * res - off >= radius) return true;
  const Eigen::Vector2d gp = grid_->MapToGrid(p) / res;  // cell units
  const double r = radius / res;
  const int x0 = static_cast<int>(std::floor(gp.x() - r));
  const int x1 = static_cast<int>(std::floor(gp.x() + r));
  const int y0 = static_cast<int>(std::floor(gp.y() - r));
  const int y1 = static_cast<int>(std::floor(gp.y() + r));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const bool outside = x < 0 || y < 0 || x >= width_ || y >= height_;
      if (!outside && !blocking_[Index(x, y)]) continue;
      // Distance from gp to the unit square [x, x+1] x [y, y+1].
      const double dx = std::max({x - gp.x(), 0.0, gp.x() - (x + 1)});
      const double dy = std::max({y - gp.y(), 0.0, gp.y() - (y + 1)});
      if (dx * dx + dy * dy < r * r) return false;
    }
  }
  return true;
}

bool FreeSpace::SegmentIsClear(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                               double clearance) const {
  const double len = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / (0.25 * grid_->resolution()))));
  CellIndex prev = grid_->WorldToCell(a);
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / n);
    if (ClearanceAt(p) < clearance) return false;
    // Samples a quarter cell apart move at most one cell per axis; a
    // diagonal move passes a cell corner, where both side cells must be
    // clear too (else the segment slips through a diagonal pinch).
    const CellIndex c = grid_->WorldToCell(p);
    if (c.x != prev.x && c.y != prev.y &&
        (Clearance({c.x, prev.y}) < clearance || Clearance({prev.x, c.y}) < clearance)) {
      return false;
    }
    prev = c;
  }
  return true;
}

std::vector<int> FreeSpace::Components(double clearance, int* count) const {
  std::vector<int> label(clearance_.size(), -1);
  int next = 0;
  std::vector<CellIndex> stack;
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      if (label[Index(x, y)] != -1 || clearance_[Index(x, y)] < clearance) continue;
      label[Index(x, y)] = next;
      stack.push_back({x, y});
      while (!stack.empty()) {
        const CellIndex c = stack.back();
        stack.pop_back();
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = c.x + dx, ny = c.y + dy;
            if (nx < 0 || ny < 0 || nx >= width_ || ny >= height_) continue;
            const size_t i = Index(nx, ny);
            if (label[i] != -1 || clearance_[i] < clearance) continue;
            // Diagonal steps only where PlanPath takes them: both side
            // cells traversable (so every cell of a component is reachable).
            if (dx != 0 && dy != 0 &&
                (clearance_[Index(c.x + dx, c.y)] < clearance ||
                 clearance_[Index(c.x, c.y + dy)] < clearance)) {
              continue;
            }
            label[i] = next;
            stack.push_back({nx, ny});
          }
        }
      }
      ++next;
    }
  }
  if (count != nullptr) *count = next;
  return label;
}

std::vector<CellIndex> FreeSpace::LargestComponent(double clearance) const {
  int count = 0;
  const std::vector<int> label = Components(clearance, &count);
  if (count == 0) return {};
  std::vector<int> sizes(count, 0);
  for (int l : label) {
    if (l >= 0) ++sizes[l];
  }
  const int best = static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  std::vector<CellIndex> cells;
  cells.reserve(sizes[best]);
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      if (label[Index(x, y)] == best) cells.push_back({x, y});
    }
  }
  return cells;
}

std::optional<std::vector<Eigen::Vector2d>> FreeSpace::PlanPath(const Eigen::Vector2d& a,
                                                                const Eigen::Vector2d& b,
                                                                double clearance) const {
  const CellIndex ca = grid_->WorldToCell(a), cb = grid_->WorldToCell(b);
  if (Clearance(ca) < clearance || Clearance(cb) < clearance) return std::nullopt;
  if (SegmentIsClear(a, b, clearance)) return std::vector<Eigen::Vector2d>{a, b};
  const size_t n = clearance_.size();
  std::vector<int> parent(n, -1);
  std::deque<int> queue;
  const int start = static_cast<int>(Index(ca.x, ca.y));
  const int goal = static_cast<int>(Index(cb.x, cb.y));
  parent[start] = start;
  queue.push_back(start);
  auto ok = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < width_ && y < height_ && clearance_[Index(x, y)] >= clearance;
  };
  while (!queue.empty() && parent[goal] == -1) {
    const int i = queue.front();
    queue.pop_front();
    const int x = i % width_, y = i / width_;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int nx = x + dx, ny = y + dy;
        if (!ok(nx, ny)) continue;
        if (dx != 0 && dy != 0 && (!ok(x + dx, y) || !ok(x, y + dy))) continue;
        const int j = static_cast<int>(Index(nx, ny));
        if (parent[j] != -1) continue;
        parent[j] = i;
        queue.push_back(j);
      }
    }
  }
  if (parent[goal] == -1) return std::nullopt;
  std::vector<Eigen::Vector2d> cells;
  for (int i = goal; i != start; i = parent[i]) {
    cells.push_back(grid_->CellCenter({i % width_, i / width_}));
  }
  cells.push_back(a);
  std::reverse(cells.begin(), cells.end());
  cells.back() = b;
  // Line-of-sight shortcutting: from each kept point jump to the last point
  // still visible before the first blocked one.
  std::vector<Eigen::Vector2d> path{a};
  size_t i = 0;
  while (i + 1 < cells.size()) {
    size_t j = i + 1;
    while (j + 1 < cells.size() && SegmentIsClear(cells[i], cells[j + 1], clearance)) {
      ++j;
    }
    path.push_back(cells[j]);
    i = j;
  }
  return path;
}

}  // namespace annloc
