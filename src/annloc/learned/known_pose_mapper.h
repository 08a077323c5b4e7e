#ifndef ANNLOC_LEARNED_KNOWN_POSE_MAPPER_H_
#define ANNLOC_LEARNED_KNOWN_POSE_MAPPER_H_
// Occupancy grid mapping with known poses (Thrun, Burgard, Fox,
// "Probabilistic Robotics", 2005, ch. 9, Table 9.1 occupancy_grid_mapping
// with the inverse sensor model of Table 9.2 replaced by exact ray
// traversal):
//
//   l_t(m_i) = l_{t-1}(m_i) + inverse_sensor_model(m_i, x_t, z_t) - l_0,
//
// with l_0 = 0 (prior 0.5). Every beam is traversed cell by cell from the
// sensor (Amanatides & Woo, "A fast voxel traversal algorithm for ray
// tracing", Eurographics 1987): the cells it crosses before its end point
// get 'log_odds_free' (< 0), the end point cell of a return gets
// 'log_odds_occupied' (> 0). Each cell changes at most once per beam.
// Returns beyond 'max_range' are cut there and leave no hit; no-return
// beams (reading == the scan's max_range) clear free space up to
// 'no_return_free_m' (0: not at all). Log-odds are clamped to
// [log_odds_min, log_odds_max] after each update, so the map can change its
// mind about moved furniture. The final grid is trinary with map_server's
// thresholds: p = 1 - 1 / (1 + exp(l)); occupied if p > occupied_thresh,
// free if p < free_thresh, else (and for cells no beam touched) unknown.
//
//   std::vector<PosedScan> scans = io::PosedScansFromCarmen(log, "run.log");
//   KnownPoseMap m = BuildKnownPoseMap(scans, {});
//   io::WriteMapServer("map.yaml", m.grid);
#include <string>
#include <vector>

#include "Eigen/Core"
#include "annloc/geometry/pose2d.h"
#include "annloc/sensor/laser.h"
#include "annloc/world/occupancy_grid.h"

namespace annloc {

// One scan at a known robot pose.
struct PosedScan {
  Pose2D robot_pose;  // map frame (m, rad)
  Pose2D mount;       // laser in the robot frame
  LaserScan scan;
  int line = 0;       // source line (for messages), 0 if none
  double time = 0.0;  // s, the log's logger timestamp (0 if none)
};

struct KnownPoseMapperOptions {
  // Cell size (m), [0.005, 2].
  double resolution = 0.05;
  // Usable range (m, >= 0): readings at or beyond it leave no hit and clear
  // free space only up to it. 0: the scan's own max_range.
  double max_range = 0.0;
  // Free space cleared along no-return beams (m, >= 0; 0 = none), capped by
  // max_range when that is set.
  double no_return_free_m = 0.0;
  // Log-odds added for the hit cell (> 0; 2.2 ~ ln(0.9 / 0.1)) and for the
  // cells crossed (< 0; -1.5 ~ ln(0.18 / 0.82)). With these defaults one
  // observation decides a cell (sparse key-frame logs see a cell only a few
  // times), and a hit survives one later pass-through.
  double log_odds_occupied = 2.2;
  double log_odds_free = -1.5;
  // Clamping bounds (log_odds_min < 0 < log_odds_max).
  double log_odds_min = -4.0;
  double log_odds_max = 4.0;
  // Trinary thresholds on p (as map_server), 0 <= free < 0.5 < occupied <= 1.
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  // Empty border around the bounding box of all sensor positions and end
  // points (m, >= 0).
  double margin_m = 1.0;
  // Largest grid accepted, in cells (guards against a wild pose).
  long long max_cells = 100'000'000;
  // Throws InputError naming the bad field.
  void Validate() const;
};

struct KnownPoseMap {
  OccupancyGrid grid;           // trinary
  std::vector<float> log_odds;  // per cell, grid.Linear order
  size_t scans = 0;
  size_t beams = 0;  // beams traversed
  size_t hits = 0;   // beams that ended in an occupied update
};

// Builds the map (origin at the lower-left of the bounding box, yaw 0).
// Throws InputError when there are no scans or the grid would exceed
// max_cells.
KnownPoseMap BuildKnownPoseMap(const std::vector<PosedScan>& scans,
                               const KnownPoseMapperOptions& options);

// Cell-wise comparison of a built map with a reference map (any origin and
// resolution; each built cell is looked up at its centre).
struct MapAgreement {
  // Over built cells that are known (free or occupied) and fall in a known
  // reference cell: fraction with the same state.
  double known_agreement = 0.0;
  size_t known_cells = 0;
  // Over built occupied cells: fraction within 'tolerance' cells of a
  // reference occupied cell.
  double occupied_precision = 0.0;
  // Over reference wall-surface cells (occupied with a free 4-neighbour)
  // whose centre lies within 'tolerance' cells of a built free cell (i.e.
  // the wall was seen): fraction with a built occupied cell within
  // 'tolerance' reference cells.
  double wall_recall = 0.0;
  size_t wall_cells = 0;
};
MapAgreement CompareMaps(const OccupancyGrid& built, const OccupancyGrid& reference,
                         int tolerance = 1);

// The robot positions of the scans (for drawing the trajectory).
std::vector<Eigen::Vector2d> Trajectory(const std::vector<PosedScan>& scans);

}  // namespace annloc

#endif  // ANNLOC_LEARNED_KNOWN_POSE_MAPPER_H_
