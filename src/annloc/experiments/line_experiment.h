#ifndef ANNLOC_EXPERIMENTS_LINE_EXPERIMENT_H_
#define ANNLOC_EXPERIMENTS_LINE_EXPERIMENT_H_

// `annloc experiment line` (thesis section 4.1.2, Figs 4.8-4.12, Table
// 4.3): scans at points along the map x axis with N headings each, a network
// for x and one for the heading (or one for both, `combined: true`),
// evaluated on random poses along the line that are not training poses, and
// run live while the robot drives back and forth along the line turning at
// stops (the `line` path), beside odometry, an EKF fusing odometry with the
// networks (NetworkPoseSource), and the truth.
//
// The line is the `line` path's row: through the most open point of the
// largest free component, over the free run of that row (any world,
// including a bare map_server map).
//
// metrics.json layout (besides the run info RunExperiment adds):
//   network.position_error_m    |x error| (m) on held-out test poses
//   network.heading_error_deg   heading error (deg) on held-out test poses
//   odometry.position_error_m   |x error| of dead reckoning in the live run
//   odometry.heading_error_deg  heading error of dead reckoning in the live run
//   live.{network,ekf,odometry} live run errors (LiveErrorsJson: x_error_m,
//                               position_error_m (2-D, where x and y exist),
//                               heading_error_deg)
//   line.{y, x_min, x_max}      where the line was laid out (m)
//   training_time_s (all networks), inference_us_per_scan (all networks
//   together, normalisation included), network_bytes (all networks)

#include "annloc/experiments/experiment.h"

namespace annloc {

ExperimentResult RunLineExperiment(const ExperimentContext& ctx);
void RegisterLineExperiment();

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_LINE_EXPERIMENT_H_
