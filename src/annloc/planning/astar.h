#ifndef ANNLOC_PLANNING_ASTAR_H_
#define ANNLOC_PLANNING_ASTAR_H_

// Shortest paths on an occupancy grid for a disc-shaped robot: A* (Hart,
// Nilsson & Raphael, IEEE Trans. SSC 4(2), 1968) over the 8-connected cells
// of the free space eroded by the robot's radius, with the octile distance as
// the (consistent) heuristic, so the paths are optimal for the 8-connected
// metric (steps of res and res * sqrt(2)). Diagonal steps are allowed only
// when both cells beside the step are traversable (no corner cutting).
//
// Variants: to the nearest of a set of goal cells (e.g. every cell of a
// room), and the cost-to-go from every cell to a goal set (a Dijkstra field)
// with the next move from any cell, used to label path-finding data.
//
//   GridPlanner planner(grid, {.robot_radius = 0.2});
//   Plan p = planner.PlanPath(start, goal);
//   if (p.ok()) Follow(p.path);  // map coordinates, p.length_m metres

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "annloc/geometry/polygon.h"
#include "annloc/world/distance_map.h"
#include "annloc/world/occupancy_grid.h"

namespace annloc {

struct PlannerOptions {
  // Robot radius (m, >= 0; RobotOptions' default 0.2). A free cell is
  // traversable when the distance from its centre to the nearest blocking
  // cell's centre, minus half a cell (centre to edge), is >= robot_radius +
  // clearance_margin — the definition of sim/free_space.h's clearance.
  double robot_radius = 0.2;
  // Extra clearance (m, >= 0), like an inflation layer's inscribed margin.
  double clearance_margin = 0.0;
  // Unknown cells block (true, as in the ray caster) or count as free.
  bool unknown_is_occupied = true;

  // Throws InputError naming the bad key ("planner: 'robot_radius' ...").
  void Validate() const;
};

enum class PlanStatus {
  kOk,
  kStartOutsideMap,
  kGoalOutsideMap,
  kStartBlocked,  // start cell not traversable for the robot
  kGoalBlocked,   // goal cell (or every goal cell) not traversable
  kUnreachable,   // no path
};
// "ok", "start outside map", ...
std::string PlanStatusName(PlanStatus s);

struct Plan {
  PlanStatus status = PlanStatus::kUnreachable;
  // Cells from start to goal, inclusive (empty unless ok).
  std::vector<CellIndex> cells;
  // Their centres in the map frame (m).
  std::vector<Eigen::Vector2d> path;
  // Length of the cell path (m): steps of res or res * sqrt(2).
  double length_m = 0.0;
  // Cells expanded by the search.
  size_t expansions = 0;
  bool ok() const { return status == PlanStatus::kOk; }
};

// The 8 moves, counter-clockwise from east: E, NE, N, NW, W, SW, S, SE.
inline constexpr int kMoveDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
inline constexpr int kMoveDy[8] = {0, 1, 1, 1, 0, -1, -1, -1};

// A soft preference for clearance in a cost-to-go field: a step between two
// cells costs its length times 1 + weight * mean of the two cells' shortfall
// max(0, 1 - clearance / preferred_m), clearance as in PlannerOptions (the
// distance to the nearest blocking cell's edge, before the robot radius).
// The field then keeps away from walls and corners where it can and runs
// through the middle of doors. weight = 0: plain path lengths.
struct ClearancePenalty {
  double preferred_m = 0.6;  // m, > 0
  double weight = 0.0;       // >= 0
  // Throws InputError naming the bad key ("planner: ...").
  void Validate() const;
};

// Cost-to-go from every cell to the nearest goal cell along traversable
// cells (m, or penalised m with a ClearancePenalty); +infinity where no goal
// is reachable.
struct CostToGo {
  int width = 0;
  int height = 0;
  double resolution = 0.0;
  std::vector<float> cost;
  // Per-cell step weights 1 + weight * shortfall (empty: all 1).
  std::vector<float> step_weight;

  double At(const CellIndex& c) const;
  bool Reachable(const CellIndex& c) const { return std::isfinite(At(c)); }
  // The move (index into kMoveDx/kMoveDy) that starts an optimal path from
  // 'c' to the goals: the neighbour minimising step + cost (ties: the lowest
  // index); -1 at a goal (cost 0) or where no goal is reachable.
  int NextMove(const CellIndex& c) const;
};

// Keeps no reference to the grid. Thread-compatible: const methods may run
// concurrently.
class GridPlanner {
 public:
  GridPlanner(const OccupancyGrid& grid, const PlannerOptions& options);

  bool IsTraversable(const CellIndex& c) const {
    return c.x >= 0 && c.y >= 0 && c.x < width_ && c.y < height_ && traversable_[Index(c)] != 0;
  }
  CellIndex WorldToCell(const Eigen::Vector2d& p) const;
  Eigen::Vector2d CellCenter(const CellIndex& c) const;

  // A* between the cells containing map points 'start' and 'goal'.
  Plan PlanPath(const Eigen::Vector2d& start, const Eigen::Vector2d& goal) const;
  Plan PlanPathCells(const CellIndex& start, const CellIndex& goal) const;
  // A* to the nearest (by path length) traversable cell of 'goals'; the
  // heuristic is the octile distance to the goals' bounding box. Goal cells
  // outside the map or not traversable are ignored (kGoalBlocked when none
  // is left).
  Plan PlanToAny(const CellIndex& start, const std::vector<CellIndex>& goals) const;
  // The cells whose centres lie inside 'region' (e.g. a room polygon).
  std::vector<CellIndex> CellsInPolygon(const Polygon& region) const;
  // Dijkstra from the goal set outwards, optionally with a clearance
  // penalty.
  CostToGo CostToGoal(const std::vector<CellIndex>& goals,
                      const ClearancePenalty& penalty = {}) const;
  // Clearance (m) of a cell: distance from its centre to the nearest
  // blocking cell's edge, capped at robot_radius + clearance_margin + 1 m;
  // 0 outside the map.
  double Clearance(const CellIndex& c) const {
    return c.x >= 0 && c.y >= 0 && c.x < width_ && c.y < height_ ? clearance_[Index(c)] : 0.0;
  }

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  // Bytes held (traversability and clearance per cell).
  size_t ByteSize() const { return traversable_.size() + clearance_.size() * sizeof(float); }

 private:
  size_t Index(const CellIndex& c) const { return static_cast<size_t>(c.y) * width_ + c.x; }
  bool CanMove(int x, int y, int m) const;
  Plan Search(const CellIndex& start, const std::vector<CellIndex>& goals) const;

  PlannerOptions options_;
  int width_ = 0;
  int height_ = 0;
  double resolution_ = 0.0;
  Pose2D origin_;
  std::vector<uint8_t> traversable_;
  std::vector<float> clearance_;
};

}  // namespace annloc

#endif  // ANNLOC_PLANNING_ASTAR_H_
