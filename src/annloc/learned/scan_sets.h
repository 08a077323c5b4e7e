#ifndef ANNLOC_LEARNED_SCAN_SETS_H_
#define ANNLOC_LEARNED_SCAN_SETS_H_

// The scan sets the learned localizers are trained and scored on in a
// simulated world, and tracking over a drive: a training lattice over the
// free space, random held-out poses, the scans of a driven path, and
// responsible-network estimates along it with the odometry as prediction.

#include <cstdint>
#include <string>
#include <vector>

#include "annloc/geometry/pose2d.h"
#include "annloc/learned/responsible_nets.h"
#include "annloc/sim/dataset.h"
#include "annloc/sim/paths.h"
#include "annloc/sim/world_spec.h"

namespace annloc {

// A training lattice over the free space.
struct LatticeOptions {
  double spacing_m = 0.5;             // lattice spacing (m, (0, 100]); grown to fit max_points
  int headings = 8;                   // headings per point, [1, 360]
  double jitter_m = 0.1;              // uniform jitter per axis (m, >= 0)
  bool random_heading_offset = true;  // a random heading offset per point
  double margin_m = 0.1;              // wall clearance beyond the robot radius (m, >= 0)
  int max_points = 600;               // [1, 1000000]
};

// Collects the training lattice of 'spec' (laser noise on). The spacing is
// grown (x1.25 per try) until at most max_points lattice points fit; the
// spacing used is returned in *spacing_used (may be null).
Dataset CollectLattice(const WorldSpec& spec, const LatticeOptions& options, uint64_t seed,
                       double* spacing_used = nullptr);

// 'count' uniformly random free poses (random headings), laser noise on:
// poses that are not in the training set.
Dataset CollectTestPoses(const WorldSpec& spec, int count, double margin_m, uint64_t seed);

// Median microseconds of one ResponsibleNets::Estimate over 'test' scans.
double EstimateMicros(const ResponsibleNets& nets, const Dataset& test, int calls = 2000);

// One scan of a simulated drive.
struct ScanStep {
  double time = 0.0;  // s
  Pose2D truth;       // map frame
  Pose2D odometry;    // odometry pose (starts at the true start)
  std::vector<float> ranges;
};
// Drives the named path (laser and odometry noise of the world on) and keeps
// the steps that carry a scan.
std::vector<ScanStep> DriveScans(const WorldSpec& spec, const std::string& path, double duration_s,
                                 uint64_t seed, const PathOptions& path_options = {});

// Estimates every scan in order, each with the previous estimate moved by
// the odometry as the prediction (none for the first). With a learner, each
// scan is learnt (labelled with its truth) after it was estimated, every
// 'learn_every' scans (>= 1), from scan index 'learn_from' on.
std::vector<ResponsibleEstimate> TrackScans(const ResponsibleNets& nets,
                                            const std::vector<ScanStep>& steps,
                                            OnlineLearner* learner = nullptr, int learn_every = 1,
                                            size_t learn_from = 0);

}  // namespace annloc

#endif  // ANNLOC_LEARNED_SCAN_SETS_H_
