#include "annloc/sim/paths.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "annloc/common/error.h"

namespace annloc {
namespace {

// Joins 'points' (each with its spin) into a waypoint list whose consecutive
// positions are linked by clear straight segments.
std::vector<Waypoint> Connect(const FreeSpace& fs, const Eigen::Vector2d& from,
                              const std::vector<Waypoint>& points, double clearance) {
  std::vector<Waypoint> out;
  Eigen::Vector2d cur = from;
  for (const Waypoint& w : points) {
    if ((w.position - cur).norm() > 1e-9) {
      auto path = fs.PlanPath(cur, w.position, clearance);
      if (!path) {
        throw InputError("path: no collision-free connection between waypoints");
      }
      for (size_t i = 1; i + 1 < path->size(); ++i) out.push_back({(*path)[i], 0.0});
    }
    out.push_back(w);
    cur = w.position;
  }
  return out;
}

struct Run1d {
  int y = 0;
  int x0 = 0;
  int x1 = -1;
  int length() const { return x1 - x0 + 1; }
};

// The longest run of cells of row 'y' whose mask is set.
Run1d LongestRun(const std::vector<uint8_t>& mask, int width, int y) {
  Run1d best{y, 0, -1};
  int start = -1;
  for (int x = 0; x <= width; ++x) {
    const bool in = x < width && mask[static_cast<size_t>(y) * width + x];
    if (in && start < 0) start = x;
    if (!in && start >= 0) {
      if (x - start > best.length()) best = {y, start, x - 1};
      start = -1;
    }
  }
  return best;
}

}  // namespace

void PathOptions::Validate() const {
  Require(std::isfinite(margin) && margin >= 0, "path: 'margin' must be >= 0");
  Require(turns >= 1, "path: 'turns' must be >= 1");
  Require(line_stops >= 2, "path: 'line_stops' must be >= 2");
  Require(line_passes >= 1, "path: 'line_passes' must be >= 1");
  Require(loop_laps >= 1, "path: 'loop_laps' must be >= 1");
  Require(std::isfinite(lawnmower_spacing) && lawnmower_spacing > 0,
          "path: 'lawnmower_spacing' must be > 0");
  follower.Validate();
  spiral.Validate();
}

std::vector<std::string> PathNames() { return {"rotate", "line", "loop", "lawnmower", "spiral"}; }

Pose2D OpenStartPose(const FreeSpace& fs, double clearance) {
  const std::vector<CellIndex> cells = fs.LargestComponent(clearance);
  if (cells.empty()) {
    throw InputError("no free space with " + std::to_string(clearance) +
                     " m clearance for the robot in the map");
  }
  CellIndex best = cells.front();
  for (const CellIndex& c : cells) {
    if (fs.Clearance(c) > fs.Clearance(best)) best = c;
  }
  const Eigen::Vector2d p = fs.grid().CellCenter(best);
  return {p.x(), p.y(), 0.0};
}

PathPlan PlanPath(const std::string& name, const FreeSpace& fs, double robot_radius,
                  const PathOptions& options) {
  options.Validate();
  Require(std::isfinite(robot_radius) && robot_radius > 0, "path: robot radius must be > 0");
  const double clearance = robot_radius + options.margin;
  const OccupancyGrid& grid = fs.grid();
  PathPlan plan;
  plan.name = name;
  plan.robot_radius = robot_radius;
  plan.start = OpenStartPose(fs, clearance);
  const Eigen::Vector2d start = plan.start.translation();

  if (name == "rotate") {
    plan.waypoints.push_back({start, 2 * kPi * options.turns});
    return plan;
  }
  if (name == "spiral") {
    plan.spiral = true;
    return plan;
  }

  const std::vector<CellIndex> cells = fs.LargestComponent(clearance);
  const int w = grid.width();
  std::vector<uint8_t> mask(static_cast<size_t>(w) * grid.height(), 0);
  for (const CellIndex& c : cells) mask[grid.Linear(c)] = 1;

  if (name == "line") {
    // The free run of the start's row (a line along the grid's x axis, which
    // is the map x axis unless the map origin is rotated).
    const CellIndex sc = grid.WorldToCell(start);
    int x0 = sc.x, x1 = sc.x;
    while (x0 - 1 >= 0 && mask[grid.Linear({x0 - 1, sc.y})]) --x0;
    while (x1 + 1 < w && mask[grid.Linear({x1 + 1, sc.y})]) ++x1;
    const Eigen::Vector2d a = grid.CellCenter({x0, sc.y});
    const Eigen::Vector2d b = grid.CellCenter({x1, sc.y});
    std::vector<Waypoint> points{{a, 0.0}};
    for (int pass = 0; pass < options.line_passes; ++pass) {
      const int n = options.line_stops;
      for (int k = 0; k < n; ++k) {
        const double t = static_cast<double>(k) / (n - 1);
        points.push_back({a + (b - a) * t, 2 * kPi});
      }
      for (int k = n - 2; k >= 0; --k) {
        const double t = static_cast<double>(k) / (n - 1);
        points.push_back({a + (b - a) * t, k == 0 ? 0.0 : 2 * kPi});
      }
    }
    // The first stop at 'a' spins after arriving; drop the plain arrival.
    points.erase(points.begin());
    plan.waypoints = Connect(fs, start, points, clearance);
    return plan;
  }

  if (name == "loop") {
    Eigen::Vector2d lo(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
    Eigen::Vector2d hi = -lo;
    for (const CellIndex& c : cells) {
      const Eigen::Vector2d p = grid.CellCenter(c);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const Eigen::Vector2d corners[4] = {
        {lo.x(), lo.y()}, {hi.x(), lo.y()}, {hi.x(), hi.y()}, {lo.x(), hi.y()}};
    std::vector<Eigen::Vector2d> extreme;
    for (const Eigen::Vector2d& k : corners) {
      Eigen::Vector2d best = grid.CellCenter(cells.front());
      for (const CellIndex& c : cells) {
        const Eigen::Vector2d p = grid.CellCenter(c);
        if ((p - k).squaredNorm() < (best - k).squaredNorm()) best = p;
      }
      if (extreme.empty() || (extreme.back() - best).norm() > 1e-9) extreme.push_back(best);
    }
    if (extreme.size() > 1 && (extreme.back() - extreme.front()).norm() < 1e-9) {
      extreme.pop_back();
    }
    plan.start = {extreme[0].x(), extreme[0].y(), 0.0};
    if (extreme.size() > 1) {
      const Eigen::Vector2d d = extreme[1] - extreme[0];
      plan.start.theta = std::atan2(d.y(), d.x());
    }
    std::vector<Waypoint> points;
    for (int lap = 0; lap < options.loop_laps; ++lap) {
      for (size_t i = 1; i <= extreme.size(); ++i) {
        points.push_back({extreme[i % extreme.size()], 0.0});
      }
    }
    plan.waypoints = Connect(fs, extreme[0], points, clearance);
    return plan;
  }

  if (name == "lawnmower") {
    const int lane =
        std::max(1, static_cast<int>(std::lround(options.lawnmower_spacing / grid.resolution())));
    int y_lo = grid.height(), y_hi = -1;
    for (const CellIndex& c : cells) {
      y_lo = std::min(y_lo, c.y);
      y_hi = std::max(y_hi, c.y);
    }
    std::vector<Waypoint> points;
    bool forward = true;
    // Lanes centred in the component's row range.
    const int span = y_hi - y_lo;
    const int first = y_lo + (span % lane) / 2;
    for (int y = first; y <= y_hi; y += lane) {
      const Run1d run = LongestRun(mask, w, y);
      if (run.length() <= 0) continue;
      const Eigen::Vector2d a = grid.CellCenter({run.x0, y});
      const Eigen::Vector2d b = grid.CellCenter({run.x1, y});
      points.push_back({forward ? a : b, 0.0});
      if (run.length() > 1) points.push_back({forward ? b : a, 0.0});
      forward = !forward;
    }
    Require(!points.empty(), "path: no lawnmower lane fits the map");
    plan.start = {points[0].position.x(), points[0].position.y(), 0.0};
    if (points.size() > 1) {
      const Eigen::Vector2d d = points[1].position - points[0].position;
      plan.start.theta = std::atan2(d.y(), d.x());
    }
    plan.waypoints = Connect(fs, points[0].position, points, clearance);
    return plan;
  }

  throw InputError("unknown path '" + name + "' (valid: rotate, line, loop, lawnmower, spiral)");
}

std::unique_ptr<Controller> MakePathController(const PathPlan& plan, const PathOptions& options) {
  if (plan.spiral) {
    SpiralOptions spiral = options.spiral;
    spiral.robot_radius = plan.robot_radius;
    return std::make_unique<SpiralController>(spiral);
  }
  return std::make_unique<WaypointFollower>(plan.waypoints, options.follower);
}

}  // namespace annloc
