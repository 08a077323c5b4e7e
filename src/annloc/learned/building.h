#ifndef ANNLOC_LEARNED_BUILDING_H_
#define ANNLOC_LEARNED_BUILDING_H_

// Training the learned localizers on a building's map and running them over
// a scan sequence: the steps the map-free localizers take from a map (or a
// log's map) to answers, shared by the experiments and the product.
//
//   std::vector<CellIndex> free = FreeCells(map, 0.3);
//   Rng rng(seed);
//   std::vector<Pose2D> poses = SampleFreePoses(map, free, 30000, rng);
//   std::vector<ResponsibleNets> members = TrainEnsemble(train, opt, 3, 0, 0, 2);
//   RangeProfileNets profiles = TrainRangeProfilesInMap(map, positions, po, 20.0, 2);
//   SequenceVote vote(members, seq_opt, ProfileCheck(profiles, laser, 0.3, 4));
//   SequenceVoteTrace trace = RunSequenceVote(vote, scans);

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "Eigen/Core"
#include "annloc/common/random.h"
#include "annloc/geometry/pose2d.h"
#include "annloc/learned/range_profile_nets.h"
#include "annloc/learned/responsible_nets.h"
#include "annloc/learned/sequence_vote.h"
#include "annloc/sensor/laser.h"
#include "annloc/sensor/ray_caster.h"
#include "annloc/sim/dataset.h"
#include "annloc/world/occupancy_grid.h"

namespace annloc {

// The free cells of 'map' at least 'clearance_m' (m, >= 0) from every
// occupied or unknown cell: where a robot can stand, not the specks of free
// space seen through doors and windows. Row-major order (y, then x).
std::vector<CellIndex> FreeCells(const OccupancyGrid& map, double clearance_m);

// 'count' poses drawn uniformly over 'cells' (uniform within each cell)
// with uniform headings in [-pi, pi); appended to 'out'. REQUIRES cells not
// empty when count > 0.
void SampleFreePoses(const OccupancyGrid& map, std::span<const CellIndex> cells, int count,
                     Rng& rng, std::vector<Pose2D>& out);

// 'members' responsible networks trained on 'train' with seeds
// DeriveSeed(options.seed, seed_base + m) (so on different region splits);
// 'regions' > 0 overrides options.split.regions. Members train side by
// side, one thread each (a member's networks do not depend on its thread
// count); a single member uses options.threads. 'threads' >= 1.
std::vector<ResponsibleNets> TrainEnsemble(const Dataset& train,
                                           const ResponsibleNetsOptions& options, int members,
                                           int regions, uint64_t seed_base, int threads);

// Range-profile networks trained on ray casts in 'map' at 'positions' (map
// frame, m): options.bearings map-frame bearings each, ranges up to
// 'max_range' (m, > 0; also options.max_range). Casts run on 'threads'.
RangeProfileNets TrainRangeProfilesInMap(const OccupancyGrid& map,
                                         const std::vector<Eigen::Vector2d>& positions,
                                         RangeProfileNetsOptions options, double max_range,
                                         int threads);

// SequenceVote's candidate checks (in [0, 1]: the fraction of the scan's
// returns, every stride-th beam with a range below the limit, within
// tolerance_m of the predicted range). The referenced objects must outlive
// the check.
//  - the range-profile networks' (RangeProfileNets::Check);
CandidateCheck ProfileCheck(const RangeProfileNets& nets, const LaserOptions& laser,
                            double tolerance_m, int stride);
//  - the map's own ray casts up to 'max_range' (m): a map at run time, the
//    bound of what a check can tell.
CandidateCheck MapCheck(const RayCaster& caster, const LaserOptions& laser, double tolerance_m,
                        int stride, double max_range);

// One scan of a sequence for the vote.
struct SequenceScan {
  std::span<const float> ranges;
  double time_s = 0.0;  // stamp (s)
  // false: the vote skips the scan and starts afresh after it (e.g. a scan
  // its networks trained on, where an answer would not count).
  bool use = true;
};
struct SequenceVoteTrace {
  std::vector<std::optional<Pose2D>> answers;  // per scan; nullopt where skipped
  std::vector<double> update_us;               // wall time of each Update (us)
  // Scans stamped before the one read just before them (read with dt 0).
  int time_reversals = 0;
};
// Runs 'vote' over 'scans' in order: dt is the time since the previous
// scan when that one was used too (else 0).
SequenceVoteTrace RunSequenceVote(SequenceVote& vote, std::span<const SequenceScan> scans);

}  // namespace annloc

#endif  // ANNLOC_LEARNED_BUILDING_H_
