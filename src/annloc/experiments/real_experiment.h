#ifndef ANNLOC_EXPERIMENTS_REAL_EXPERIMENT_H_
#define ANNLOC_EXPERIMENTS_REAL_EXPERIMENT_H_
// The `real` experiment: annloc on the shipped real laser logs (Intel Research
// Lab, ACES, MIT CSAIL; data/ in the source tree, see each PROVENANCE.md).
//
//   annloc experiment real [--quick] -o OUT [--set dataset=mit-csail]
//
// Per building: the map built from the GMapping-corrected log at its
// reference poses (known_pose_mapper.h); scan -> (x, y, heading) networks
// trained on some whole trajectory segments and tested on the others
// (temporally disjoint, see SegmentSplit), trained on the real scans and,
// for the sim-to-real gap, only on scans simulated in the built map at the
// same poses with the log's laser geometry and no-return rate. On MIT CSAIL
// also dead reckoning, MCL, EKF and the hybrid on the raw odometry and raw
// scans (mit-csail.clf.gz; every scan from the first to the last paired one,
// config 'all_scans'), scored at the scans that have a corrected reference
// pose (csail-corrected-to-raw.txt), from the true start (tracking) and
// from no prior (global). configs/real.yaml documents every key.
//
// Dataset lookup: config key 'datasets_dir' (io::FindDatasetsDirectory).
#include "annloc/learned/log_evaluation.h"  // SegmentSplit

namespace annloc {

// Registers "real".
void RegisterRealExperiment();

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_REAL_EXPERIMENT_H_
