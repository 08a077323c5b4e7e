#include "annloc/planning/astar.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "annloc/common/error.h"

namespace annloc {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;
constexpr double kInf = std::numeric_limits<double>::infinity();

double MoveCost(int m) { return (m % 2 == 0) ? 1.0 : kSqrt2; }

// Octile distance in cells.
double Octile(int dx, int dy) {
  dx = std::abs(dx);
  dy = std::abs(dy);
  return std::max(dx, dy) + (kSqrt2 - 1.0) * std::min(dx, dy);
}

struct Node {
  double f;
  double g;
  uint32_t index;
  // Min-heap on f; ties: larger g first (deeper), then lower index.
  bool operator<(const Node& o) const {
    if (f != o.f) return f > o.f;
    if (g != o.g) return g < o.g;
    return index > o.index;
  }
};

}  // namespace

void PlannerOptions::Validate() const {
  Require(std::isfinite(robot_radius) && robot_radius >= 0, "planner: 'robot_radius' must be >= 0");
  Require(std::isfinite(clearance_margin) && clearance_margin >= 0,
          "planner: 'clearance_margin' must be >= 0");
}

void ClearancePenalty::Validate() const {
  Require(std::isfinite(preferred_m) && preferred_m > 0,
          "planner: 'preferred_clearance_m' must be > 0");
  Require(std::isfinite(weight) && weight >= 0, "planner: 'clearance_weight' must be >= 0");
}

std::string PlanStatusName(PlanStatus s) {
  switch (s) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kStartOutsideMap:
      return "start outside map";
    case PlanStatus::kGoalOutsideMap:
      return "goal outside map";
    case PlanStatus::kStartBlocked:
      return "start blocked";
    case PlanStatus::kGoalBlocked:
      return "goal blocked";
    case PlanStatus::kUnreachable:
      return "unreachable";
  }
  return "?";
}

double CostToGo::At(const CellIndex& c) const {
  if (c.x < 0 || c.y < 0 || c.x >= width || c.y >= height) return kInf;
  return cost[static_cast<size_t>(c.y) * width + c.x];
}

int CostToGo::NextMove(const CellIndex& c) const {
  const double here = At(c);
  if (!std::isfinite(here) || here == 0.0) return -1;
  int best = -1;
  double best_cost = kInf;
  for (int m = 0; m < 8; ++m) {
    const CellIndex n{c.x + kMoveDx[m], c.y + kMoveDy[m]};
    const double cn = At(n);
    if (!std::isfinite(cn)) continue;
    // No corner cutting: for a reachable cell, a traversable neighbour is
    // reachable too, so "finite cost" stands for "traversable".
    if (m % 2 == 1 && (!std::isfinite(At({c.x + kMoveDx[m], c.y})) ||
                       !std::isfinite(At({c.x, c.y + kMoveDy[m]})))) {
      continue;
    }
    const double w = step_weight.empty()
                         ? 1.0
                         : 0.5 * (step_weight[static_cast<size_t>(c.y) * width + c.x] +
                                  step_weight[static_cast<size_t>(n.y) * width + n.x]);
    const double total = cn + MoveCost(m) * resolution * w;
    if (total < best_cost - 1e-9) {
      best_cost = total;
      best = m;
    }
  }
  return best;
}

GridPlanner::GridPlanner(const OccupancyGrid& grid, const PlannerOptions& options)
    : options_(options) {
  options_.Validate();
  Require(!grid.empty(), "planner: empty grid");
  width_ = grid.width();
  height_ = grid.height();
  resolution_ = grid.resolution();
  origin_ = grid.origin();
  const double need = options_.robot_radius + options_.clearance_margin;
  const DistanceMap dm(grid, need + 2 * resolution_ + 1.0, options_.unknown_is_occupied);
  traversable_.assign(static_cast<size_t>(width_) * height_, 0);
  clearance_.assign(static_cast<size_t>(width_) * height_, 0.0f);
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const CellState s = grid.state(x, y);
      const bool open =
          s == CellState::kFree || (s == CellState::kUnknown && !options_.unknown_is_occupied);
      // Centre-to-centre distance minus half a cell: clearance to the edge.
      const double clearance = open ? std::max(0.0, dm.At({x, y}) - 0.5 * resolution_) : 0.0;
      clearance_[Index({x, y})] = static_cast<float>(clearance);
      if (open && clearance >= need - 1e-9) traversable_[Index({x, y})] = 1;
    }
  }
}

CellIndex GridPlanner::WorldToCell(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d g = origin_.inverse() * p;
  return {static_cast<int>(std::floor(g.x() / resolution_)),
          static_cast<int>(std::floor(g.y() / resolution_))};
}

Eigen::Vector2d GridPlanner::CellCenter(const CellIndex& c) const {
  return origin_ * Eigen::Vector2d((c.x + 0.5) * resolution_, (c.y + 0.5) * resolution_);
}

bool GridPlanner::CanMove(int x, int y, int m) const {
  const int nx = x + kMoveDx[m], ny = y + kMoveDy[m];
  if (!IsTraversable({nx, ny})) return false;
  if (m % 2 == 1) {
    return IsTraversable({nx, y}) && IsTraversable({x, ny});
  }
  return true;
}

Plan GridPlanner::PlanPath(const Eigen::Vector2d& start, const Eigen::Vector2d& goal) const {
  return PlanPathCells(WorldToCell(start), WorldToCell(goal));
}

Plan GridPlanner::PlanPathCells(const CellIndex& start, const CellIndex& goal) const {
  Plan p;
  auto inside = [&](const CellIndex& c) {
    return c.x >= 0 && c.y >= 0 && c.x < width_ && c.y < height_;
  };
  if (!inside(start)) {
    p.status = PlanStatus::kStartOutsideMap;
    return p;
  }
  if (!inside(goal)) {
    p.status = PlanStatus::kGoalOutsideMap;
    return p;
  }
  return PlanToAny(start, {goal});
}

Plan GridPlanner::PlanToAny(const CellIndex& start, const std::vector<CellIndex>& goals) const {
  Plan p;
  if (start.x < 0 || start.y < 0 || start.x >= width_ || start.y >= height_) {
    p.status = PlanStatus::kStartOutsideMap;
    return p;
  }
  if (!IsTraversable(start)) {
    p.status = PlanStatus::kStartBlocked;
    return p;
  }
  std::vector<CellIndex> usable;
  for (const CellIndex& g : goals) {
    if (IsTraversable(g)) usable.push_back(g);
  }
  if (usable.empty()) {
    p.status = PlanStatus::kGoalBlocked;
    return p;
  }
  return Search(start, usable);
}

Plan GridPlanner::Search(const CellIndex& start, const std::vector<CellIndex>& goals) const {
  const size_t n = traversable_.size();
  std::vector<uint8_t> is_goal(n, 0);
  int lo_x = width_, lo_y = height_, hi_x = -1, hi_y = -1;
  for (const CellIndex& g : goals) {
    is_goal[Index(g)] = 1;
    lo_x = std::min(lo_x, g.x);
    lo_y = std::min(lo_y, g.y);
    hi_x = std::max(hi_x, g.x);
    hi_y = std::max(hi_y, g.y);
  }
  // Octile distance to the goals' bounding box: admissible and consistent
  // (1-Lipschitz in the octile metric).
  auto h = [&](int x, int y) {
    const int dx = std::max({0, lo_x - x, x - hi_x});
    const int dy = std::max({0, lo_y - y, y - hi_y});
    return Octile(dx, dy);
  };
  std::vector<double> g(n, kInf);
  std::vector<int32_t> parent(n, -1);
  std::vector<uint8_t> closed(n, 0);
  std::priority_queue<Node> open;
  const uint32_t s = static_cast<uint32_t>(Index(start));
  g[s] = 0.0;
  open.push({h(start.x, start.y), 0.0, s});
  Plan p;
  int64_t reached = -1;
  while (!open.empty()) {
    const Node cur = open.top();
    open.pop();
    if (closed[cur.index]) continue;
    closed[cur.index] = 1;
    ++p.expansions;
    if (is_goal[cur.index]) {
      reached = cur.index;
      break;
    }
    const int x = static_cast<int>(cur.index % width_);
    const int y = static_cast<int>(cur.index / width_);
    for (int m = 0; m < 8; ++m) {
      if (!CanMove(x, y, m)) continue;
      const int nx = x + kMoveDx[m], ny = y + kMoveDy[m];
      const uint32_t ni = static_cast<uint32_t>(Index({nx, ny}));
      if (closed[ni]) continue;
      const double ng = cur.g + MoveCost(m);
      if (ng < g[ni]) {
        g[ni] = ng;
        parent[ni] = static_cast<int32_t>(cur.index);
        open.push({ng + h(nx, ny), ng, ni});
      }
    }
  }
  if (reached < 0) {
    p.status = PlanStatus::kUnreachable;
    return p;
  }
  p.status = PlanStatus::kOk;
  p.length_m = g[reached] * resolution_;
  for (int64_t i = reached; i >= 0; i = parent[i]) {
    p.cells.push_back({static_cast<int>(i % width_), static_cast<int>(i / width_)});
  }
  std::reverse(p.cells.begin(), p.cells.end());
  p.path.reserve(p.cells.size());
  for (const CellIndex& c : p.cells) p.path.push_back(CellCenter(c));
  return p;
}

std::vector<CellIndex> GridPlanner::CellsInPolygon(const Polygon& region) const {
  std::vector<CellIndex> out;
  if (region.vertices.size() < 3) return out;
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      if (region.Contains(CellCenter({x, y}))) out.push_back({x, y});
    }
  }
  return out;
}

CostToGo GridPlanner::CostToGoal(const std::vector<CellIndex>& goals,
                                 const ClearancePenalty& penalty) const {
  penalty.Validate();
  CostToGo field;
  field.width = width_;
  field.height = height_;
  field.resolution = resolution_;
  const size_t n = traversable_.size();
  if (penalty.weight > 0) {
    field.step_weight.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const double shortfall = std::max(0.0, 1.0 - clearance_[i] / penalty.preferred_m);
      field.step_weight[i] = static_cast<float>(1.0 + penalty.weight * shortfall);
    }
  }
  std::vector<double> g(n, kInf);
  std::priority_queue<Node> open;
  for (const CellIndex& c : goals) {
    if (!IsTraversable(c)) continue;
    const uint32_t i = static_cast<uint32_t>(Index(c));
    g[i] = 0.0;
    open.push({0.0, 0.0, i});
  }
  std::vector<uint8_t> closed(n, 0);
  while (!open.empty()) {
    const Node cur = open.top();
    open.pop();
    if (closed[cur.index]) continue;
    closed[cur.index] = 1;
    const int x = static_cast<int>(cur.index % width_);
    const int y = static_cast<int>(cur.index / width_);
    // Moves are symmetric (the corner rule is too), so searching outwards
    // from the goals gives the cost *to* them.
    for (int m = 0; m < 8; ++m) {
      if (!CanMove(x, y, m)) continue;
      const uint32_t ni = static_cast<uint32_t>(Index({x + kMoveDx[m], y + kMoveDy[m]}));
      const double w = field.step_weight.empty()
                           ? 1.0
                           : 0.5 * (field.step_weight[cur.index] + field.step_weight[ni]);
      const double ng = cur.g + MoveCost(m) * w;
      if (!closed[ni] && ng < g[ni]) {
        g[ni] = ng;
        open.push({ng, ng, ni});
      }
    }
  }
  field.cost.resize(n);
  for (size_t i = 0; i < n; ++i) {
    field.cost[i] = static_cast<float>(g[i] * resolution_);
  }
  return field;
}

}  // namespace annloc
