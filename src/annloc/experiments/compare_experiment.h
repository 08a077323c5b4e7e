#ifndef ANNLOC_EXPERIMENTS_COMPARE_EXPERIMENT_H_
#define ANNLOC_EXPERIMENTS_COMPARE_EXPERIMENT_H_

// compare: the localizers side by side. Methods dr,
// markov, mcl, ekf (odometry + the network's pose), ann (the network alone)
// and hybrid (MCL + network proposals, Lenser & Veloso ICRA 2000) in three
// scenarios - tracking (start known up to small noise), global (start
// unknown) and kidnapped (tracking start, then the true pose jumps mid-run
// while the odometry does not) - on several worlds, over many seeds.
//
// Per world one responsible-networks model (Swords 2012, section 4.1.3; see
// responsible_nets.h) is trained on the world's free-space lattice and cached
// in OUTDIR/nets/<world>/ (reused when its settings match), so every seed and
// method shares it.
//
// metrics.json layout:
//   <method>/<scenario>/{position_error_m, heading_error_deg,
//       time_to_localize_scans, success_rate, localized_within_10_rate,
//       update_us, runtime_bytes, seeds}       pooled over all worlds
//   worlds/<world>/<method>/<scenario>/...     the same per world
//   worlds/<world>/network/{...}               the network's held-out errors
//   timing/{mcl_5000_update_us, network_update_us, network_cost_fraction}
// Config keys: see RunCompare's ConfigReader calls (documented in
// compare_experiment.cc).

#include "annloc/experiments/experiment.h"

namespace annloc {

ExperimentResult RunCompare(const ExperimentContext& ctx);

// Registers "compare".
void RegisterCompare();

}  // namespace annloc

#endif  // ANNLOC_EXPERIMENTS_COMPARE_EXPERIMENT_H_
