#ifndef ANNLOC_IO_POSED_SCANS_H_
#define ANNLOC_IO_POSED_SCANS_H_

// CARMEN logs as scans at known poses (the input of BuildKnownPoseMap), and
// the figure of a built map with the trajectory over it.

#include <string>
#include <vector>

#include "Eigen/Core"
#include "annloc/io/carmen.h"
#include "annloc/io/image.h"
#include "annloc/learned/known_pose_mapper.h"
#include "annloc/world/occupancy_grid.h"

namespace annloc::io {

// Where the poses of a CARMEN log's scans come from.
enum class MapPoseSource {
  // TRUEPOS when the log has them (simulated logs), else the laser's pose.
  kAuto,
  kLaserPose,  // the laser line's x y theta (corrected pose in gfs logs)
  kTruePos,    // the last TRUEPOS before the laser line
};

// The front-laser scans (FLASER, ROBOTLASER1; RLASER and RAWLASER1 are
// skipped) of a log with their poses. Throws InputError "<name>: ..." when
// the log has no usable scan, or "<name>:<line>: ..." for a scan without a
// pose (RAWLASER1 / no TRUEPOS before it).
std::vector<PosedScan> PosedScansFromCarmen(const CarmenLog& log, const std::string& name,
                                            MapPoseSource source = MapPoseSource::kAuto);

// The map (free white, occupied black, unknown grey) with the trajectory
// drawn over it in kTruthColor; 'scale' pixels per cell, [1, 16], 0 =
// automatic (so the longer side has at least ~800 pixels, at most 4).
RgbImage RenderMapWithTrajectory(const OccupancyGrid& grid,
                                 const std::vector<Eigen::Vector2d>& trajectory, int scale = 0);

}  // namespace annloc::io

#endif  // ANNLOC_IO_POSED_SCANS_H_
