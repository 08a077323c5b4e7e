#ifndef ANNLOC_EXPERIMENTS_CROWD_EXPERIMENT_H_
#define ANNLOC_EXPERIMENTS_CROWD_EXPERIMENT_H_

// crowd: the localizers among people the map does not show. One robot drives
// a path through a world with 0, 5, 20 or 50 random-walking people (discs
// every laser sees, MultiSimulator); dr, mcl, hybrid, ann and sequence
// localize it from its scans and odometry, in a tracking scenario (start
// known up to small noise) and a global one (start unknown), over several
// seeds. The learned methods read one localization model per world
// (TrainModel), trained on scans of the empty map; the map-based methods
// read the empty map. Per seed the robot's drive is the same whatever the
// people count (the people do not block it, and its noise streams are its
// own), and the people of a smaller crowd are the first of a larger one.
// Last, two robots drive the path in opposite directions in the first world,
// each an obstacle in the other's scans, and each is localized.
//
// metrics.json layout:
//   worlds/<world>/<method>/<scenario>/people_<n>/{position_error_m:
//       {median, p95} (pooled over scans and seeds, no estimate = +inf, null
//       when infinite), localized_within_<k>_rate, seeds}
//   two_robots/<method>/<scenario>/{...the same...}
// Config keys: configs/crowd.yaml (documented in crowd_experiment.cc).

#include "annloc/experiments/experiment.h"

namespace annloc {

ExperimentResult RunCrowd(const ExperimentContext& ctx);

// Registers "crowd".
void RegisterCrowd();

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_CROWD_EXPERIMENT_H_
