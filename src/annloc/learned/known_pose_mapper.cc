#include "annloc/learned/known_pose_mapper.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "annloc/common/error.h"

namespace annloc {
namespace {

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

// The usable length of a beam and whether it ends in a hit.
struct BeamEnd {
  double length = 0.0;
  bool hit = false;
};

BeamEnd BeamLength(float reading, const LaserScan& scan, const KnownPoseMapperOptions& o) {
  const double cap = o.max_range > 0.0 ? o.max_range : scan.max_range;
  const double r = reading;
  if (!std::isfinite(r) || r <= 0.0) return {};
  const bool no_return = r >= scan.max_range;
  if (no_return) {
    double free = o.no_return_free_m;
    if (o.max_range > 0.0) free = std::min(free, o.max_range);
    return {free, false};
  }
  if (r < scan.min_range) return {};
  if (r >= cap) return {cap, false};
  return {r, true};
}

}  // namespace

void KnownPoseMapperOptions::Validate() const {
  auto check = [](bool ok, const std::string& what) {
    if (!ok) throw InputError("known-pose mapper: " + what);
  };
  check(std::isfinite(resolution) && resolution >= 0.005 && resolution <= 2.0,
        "'resolution' must be in [0.005, 2] m, got " + Num(resolution));
  check(std::isfinite(max_range) && max_range >= 0.0,
        "'max_range' must be >= 0 m, got " + Num(max_range));
  check(std::isfinite(no_return_free_m) && no_return_free_m >= 0.0,
        "'no_return_free_m' must be >= 0 m, got " + Num(no_return_free_m));
  check(log_odds_occupied > 0.0, "'log_odds_occupied' must be > 0");
  check(log_odds_free < 0.0, "'log_odds_free' must be < 0");
  check(log_odds_min < 0.0 && log_odds_max > 0.0, "'log_odds_min' must be < 0 < 'log_odds_max'");
  check(free_thresh >= 0.0 && free_thresh < 0.5 && occupied_thresh > 0.5 && occupied_thresh <= 1.0,
        "thresholds need 0 <= 'free_thresh' < 0.5 < 'occupied_thresh' <= 1");
  check(std::isfinite(margin_m) && margin_m >= 0.0, "'margin_m' must be >= 0 m");
  check(max_cells >= 1, "'max_cells' must be >= 1");
}

KnownPoseMap BuildKnownPoseMap(const std::vector<PosedScan>& scans,
                               const KnownPoseMapperOptions& o) {
  o.Validate();
  if (scans.empty()) throw InputError("known-pose mapper: no scans to map");
  // Bounding box of sensor positions and beam end points.
  double lo_x = std::numeric_limits<double>::infinity(), lo_y = lo_x;
  double hi_x = -lo_x, hi_y = -lo_x;
  auto grow = [&](double x, double y) {
    lo_x = std::min(lo_x, x);
    lo_y = std::min(lo_y, y);
    hi_x = std::max(hi_x, x);
    hi_y = std::max(hi_y, y);
  };
  for (const PosedScan& s : scans) {
    if (!s.robot_pose.IsFinite() || !s.mount.IsFinite()) {
      throw InputError("known-pose mapper: scan at line " + std::to_string(s.line) +
                       " has a non-finite pose");
    }
    const Pose2D sensor = s.robot_pose * s.mount;
    grow(sensor.x, sensor.y);
    for (size_t i = 0; i < s.scan.size(); ++i) {
      const BeamEnd e = BeamLength(s.scan.ranges[i], s.scan, o);
      if (e.length <= 0.0) continue;
      const double a = sensor.theta + s.scan.BeamAngle(i);
      grow(sensor.x + e.length * std::cos(a), sensor.y + e.length * std::sin(a));
    }
  }
  lo_x -= o.margin_m;
  lo_y -= o.margin_m;
  hi_x += o.margin_m;
  hi_y += o.margin_m;
  const double nx_d = std::ceil((hi_x - lo_x) / o.resolution) + 1;
  const double ny_d = std::ceil((hi_y - lo_y) / o.resolution) + 1;
  if (nx_d * ny_d > static_cast<double>(o.max_cells) || nx_d > 1e6 || ny_d > 1e6) {
    throw InputError("known-pose mapper: the map would have " + Num(nx_d) + " x " + Num(ny_d) +
                     " cells (more than 'max_cells' " + std::to_string(o.max_cells) +
                     "); check the poses or raise the resolution");
  }
  const int nx = static_cast<int>(nx_d), ny = static_cast<int>(ny_d);
  KnownPoseMap out;
  out.grid = OccupancyGrid(nx, ny, o.resolution, Pose2D{lo_x, lo_y, 0.0}, CellState::kUnknown);
  std::vector<float>& lo = out.log_odds;
  lo.assign(static_cast<size_t>(nx) * ny, 0.0f);
  auto update = [&](int cx, int cy, double delta) {
    float& v = lo[static_cast<size_t>(cy) * nx + cx];
    v = static_cast<float>(std::clamp(v + delta, o.log_odds_min, o.log_odds_max));
  };
  std::vector<unsigned char> touched(lo.size(), 0);
  for (const PosedScan& s : scans) {
    ++out.scans;
    const Pose2D sensor = s.robot_pose * s.mount;
    // Grid coordinates in cells.
    const double gx = (sensor.x - lo_x) / o.resolution;
    const double gy = (sensor.y - lo_y) / o.resolution;
    for (size_t i = 0; i < s.scan.size(); ++i) {
      const BeamEnd e = BeamLength(s.scan.ranges[i], s.scan, o);
      if (e.length <= 0.0) continue;
      ++out.beams;
      const double a = sensor.theta + s.scan.BeamAngle(i);
      const double dx = std::cos(a), dy = std::sin(a);
      const double len = e.length / o.resolution;  // cells
      // Amanatides-Woo traversal from (gx, gy) for 'len' cells.
      int cx = static_cast<int>(std::floor(gx)), cy = static_cast<int>(std::floor(gy));
      const int end_x = static_cast<int>(std::floor(gx + dx * len));
      const int end_y = static_cast<int>(std::floor(gy + dy * len));
      const int step_x = dx > 0 ? 1 : -1, step_y = dy > 0 ? 1 : -1;
      const double inf = std::numeric_limits<double>::infinity();
      const double t_dx = dx != 0.0 ? std::abs(1.0 / dx) : inf;
      const double t_dy = dy != 0.0 ? std::abs(1.0 / dy) : inf;
      double t_x = dx > 0 ? (cx + 1 - gx) * t_dx : dx < 0 ? (gx - cx) * t_dx : inf;
      double t_y = dy > 0 ? (cy + 1 - gy) * t_dy : dy < 0 ? (gy - cy) * t_dy : inf;
      while (true) {
        const bool at_end = (cx == end_x && cy == end_y) || std::min(t_x, t_y) > len;
        if (at_end) {
          if (cx >= 0 && cy >= 0 && cx < nx && cy < ny) {
            // A return marks its end cell occupied; a cut or no-return beam
            // crossed (part of) it.
            update(cx, cy, e.hit ? o.log_odds_occupied : o.log_odds_free);
            touched[static_cast<size_t>(cy) * nx + cx] = 1;
            if (e.hit) ++out.hits;
          }
          break;
        }
        if (cx < 0 || cy < 0 || cx >= nx || cy >= ny) break;  // cannot happen (box)
        update(cx, cy, o.log_odds_free);
        touched[static_cast<size_t>(cy) * nx + cx] = 1;
        if (t_x < t_y) {
          cx += step_x;
          t_x += t_dx;
        } else {
          cy += step_y;
          t_y += t_dy;
        }
      }
    }
  }
  // Trinary thresholds in log-odds: p > t  <=>  l > ln(t / (1 - t)).
  const double l_occ = std::log(o.occupied_thresh / (1.0 - o.occupied_thresh));
  const double l_free = o.free_thresh > 0.0 ? std::log(o.free_thresh / (1.0 - o.free_thresh))
                                            : -std::numeric_limits<double>::infinity();
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      const size_t k = static_cast<size_t>(y) * nx + x;
      if (!touched[k]) continue;
      if (lo[k] > l_occ) {
        out.grid.Set({x, y}, CellState::kOccupied);
      } else if (lo[k] < l_free) {
        out.grid.Set({x, y}, CellState::kFree);
      }
    }
  }
  return out;
}

MapAgreement CompareMaps(const OccupancyGrid& built, const OccupancyGrid& reference,
                         int tolerance) {
  MapAgreement m;
  auto ref_state = [&](const Eigen::Vector2d& p) {
    const CellIndex c = reference.WorldToCell(p);
    return reference.Contains(c) ? reference.state(c) : CellState::kUnknown;
  };
  auto near_state = [](const OccupancyGrid& g, const CellIndex& c, int tol, CellState s) {
    for (int dy = -tol; dy <= tol; ++dy) {
      for (int dx = -tol; dx <= tol; ++dx) {
        const CellIndex n{c.x + dx, c.y + dy};
        if (g.Contains(n) && g.state(n) == s) return true;
      }
    }
    return false;
  };
  size_t same = 0, occ = 0, occ_ok = 0;
  for (int y = 0; y < built.height(); ++y) {
    for (int x = 0; x < built.width(); ++x) {
      const CellState b = built.state(x, y);
      if (b == CellState::kUnknown) continue;
      const Eigen::Vector2d p = built.CellCenter({x, y});
      const CellState r = ref_state(p);
      if (r != CellState::kUnknown) {
        ++m.known_cells;
        if (r == b) ++same;
      }
      if (b == CellState::kOccupied) {
        ++occ;
        const double tol_m = tolerance * built.resolution();
        bool ok = false;
        for (int k = -tolerance; k <= tolerance && !ok; ++k) {
          for (int j = -tolerance; j <= tolerance && !ok; ++j) {
            ok = ref_state(p + Eigen::Vector2d(j * tol_m / std::max(tolerance, 1),
                                               k * tol_m / std::max(tolerance, 1))) ==
                 CellState::kOccupied;
          }
        }
        if (ok) ++occ_ok;
      }
    }
  }
  m.known_agreement = m.known_cells ? static_cast<double>(same) / m.known_cells : 0.0;
  m.occupied_precision = occ ? static_cast<double>(occ_ok) / occ : 0.0;
  size_t seen = 0, found = 0;
  for (int y = 0; y < reference.height(); ++y) {
    for (int x = 0; x < reference.width(); ++x) {
      if (reference.state(x, y) != CellState::kOccupied) continue;
      bool surface = false;
      const int nb[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
      for (const auto& d : nb) surface = surface || reference.IsFree({x + d[0], y + d[1]});
      if (!surface) continue;
      const Eigen::Vector2d p = reference.CellCenter({x, y});
      const CellIndex c = built.WorldToCell(p);
      const int tol_built = std::max(
          1, static_cast<int>(std::ceil(tolerance * reference.resolution() / built.resolution())));
      if (!near_state(built, c, tol_built, CellState::kFree)) continue;  // never seen
      ++seen;
      if (near_state(built, c, tol_built, CellState::kOccupied)) ++found;
    }
  }
  m.wall_cells = seen;
  m.wall_recall = seen ? static_cast<double>(found) / seen : 0.0;
  return m;
}

std::vector<Eigen::Vector2d> Trajectory(const std::vector<PosedScan>& scans) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(scans.size());
  for (const PosedScan& s : scans) out.push_back(s.robot_pose.translation());
  return out;
}

}  // namespace annloc
