#include "annloc/io/posed_scans.h"

#include <algorithm>
#include <string>
#include <utility>

#include "annloc/common/error.h"
#include "annloc/world/world.h"

namespace annloc::io {

std::vector<PosedScan> PosedScansFromCarmen(const CarmenLog& log, const std::string& name,
                                            MapPoseSource source) {
  const bool use_truth = source == MapPoseSource::kTruePos ||
                         (source == MapPoseSource::kAuto && !log.true_poses.empty());
  std::vector<PosedScan> out;
  size_t truth_i = 0;
  const CarmenTruePos* last_truth = nullptr;
  for (const CarmenLaser& l : log.lasers) {
    if (l.kind == CarmenLaser::Kind::kRlaser || l.kind == CarmenLaser::Kind::kRawLaser1) {
      continue;
    }
    PosedScan p;
    p.line = l.stamp.line;
    p.time = l.stamp.logger_timestamp;
    p.mount = l.mount;
    p.scan = l.scan;
    if (use_truth) {
      while (truth_i < log.true_poses.size() && log.true_poses[truth_i].stamp.line < l.stamp.line) {
        last_truth = &log.true_poses[truth_i];
        ++truth_i;
      }
      if (last_truth == nullptr) {
        throw InputError(name + ":" + std::to_string(l.stamp.line) +
                         ": laser line has no TRUEPOS before it (needed for its pose)");
      }
      p.robot_pose = last_truth->true_pose;
    } else {
      if (!l.has_pose) {
        throw InputError(name + ":" + std::to_string(l.stamp.line) + ": laser line has no pose");
      }
      p.robot_pose = l.pose;
    }
    out.push_back(std::move(p));
  }
  if (out.empty()) {
    throw InputError(name + ": no front laser scans (FLASER / ROBOTLASER1) to map");
  }
  return out;
}

RgbImage RenderMapWithTrajectory(const OccupancyGrid& grid,
                                 const std::vector<Eigen::Vector2d>& trajectory, int scale) {
  if (scale <= 0) {
    const int side = std::max(grid.width(), grid.height());
    scale = std::clamp(800 / std::max(side, 1), 1, 4);
  }
  World world;
  world.name = "map";
  world.grid = grid;
  RenderOptions ro;
  ro.scale = scale;
  ro.draw_rooms = false;
  ro.label_rooms = false;
  ro.line_width = scale >= 2 ? 2 : 1;
  ro.trajectories.push_back({trajectory, kTruthColor, "trajectory"});
  return RenderWorld(world, ro);
}

}  // namespace annloc::io
