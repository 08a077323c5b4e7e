#ifndef ANNLOC_EXPERIMENTS_ROTATION_EXPERIMENT_H_
#define ANNLOC_EXPERIMENTS_ROTATION_EXPERIMENT_H_

// `annloc experiment rotation` (thesis section 4.1.1, Figs 4.1-4.7, Tables
// 4.1-4.2): scans at N evenly spaced headings at fixed point(s), a network
// from scan to heading per world (default: the vacant `arena` and
// `arena-items`), evaluated on headings between the training ones with
// position jitter and laser noise, and run live while the robot turns in
// place, beside odometry and the truth.
//
// metrics.json layout (besides the run info RunExperiment adds):
//   primary_world              world the top-level numbers and targets use
//                              (arena-items by default, else the last world)
//   network.heading_error_deg  held-out test poses, {median, p95, max, ...}
//   odometry.heading_error_deg dead reckoning during the live run
//   live.{network,odometry}    live run errors (LiveErrorsJson)
//   training_time_s, inference_us_per_scan, network_bytes
//   worlds.<world>.{...}       the same per world, plus "symmetry": the
//                              fractions of test errors < 10 deg, within 10
//                              deg of 90 and of 180 deg, and the rest.

#include "annloc/experiments/experiment.h"

namespace annloc {

ExperimentResult RunRotationExperiment(const ExperimentContext& ctx);
void RegisterRotationExperiment();

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_ROTATION_EXPERIMENT_H_
