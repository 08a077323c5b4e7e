#ifndef ANNLOC_LEARNED_KIDNAP_RESPONSE_H_
#define ANNLOC_LEARNED_KIDNAP_RESPONSE_H_

// The evidential response of a localizer to kidnapping (Swords 2012,
// section 1.2: "being able to get a measure of their certainty"): a drive
// cut into segments, the robot teleported after each one to the scan of the
// drive farthest from where it was (the odometry reports no motion across
// the jump, as for a robot carried away), and per kidnap how the estimates'
// confidence drops and how soon their error recovers.

#include <cstddef>
#include <vector>

#include "annloc/learned/scan_sets.h"

namespace annloc {

struct KidnappedDrive {
  std::vector<ScanStep> steps;
  std::vector<size_t> kidnap_at;  // index in 'steps' of the first scan after each jump
  std::vector<double> jump_m;     // per jump, the distance (m) teleported
};

// 'kidnaps' + 1 segments of 'segment' scans of 'drive' (the last one
// possibly shorter at the drive's end), spliced: after each segment the
// next starts at the scan farthest (by truth) from the robot among those
// that leave a whole segment (the first such on ties). Odometry continues
// with the drive's relative motion and carries over each jump unchanged;
// times restart at 0 with spacing 'dt' (s, > 0). Throws InputError "kidnap:
// no scan farther than min_jump_m from the robot" when the farthest is
// nearer than 'min_jump_m' (m). REQUIRES segment >= 1, kidnaps >= 0,
// drive.size() >= segment.
KidnappedDrive SpliceKidnaps(const std::vector<ScanStep>& drive, size_t segment, int kidnaps,
                             double dt, double min_jump_m);

struct KidnapResponseOptions {
  double recover_m = 0.5;  // recovered: position error below this (m), (0, inf)
  int recover_hold = 5;    // for this many scans in a row, [1, inf)
};

// One kidnap's response (confidences in [0, 1]; NaN where no scan counts).
struct KidnapResponse {
  size_t scan = 0;                      // the first scan after the jump
  double jump_m = 0.0;                  // m
  double confidence_before = 0.0;       // mean over the second half of the segment before
  double confidence_first_after = 0.0;  // at the first scan after
  double confidence_min_after = 0.0;    // lowest over the first three scans after (<= 1)
  double confidence_recovered = 0.0;    // mean from the 11th scan after to the next kidnap
  double scans_to_recover = 0.0;        // scans after the jump until the error holds
                                        // below recover_m (NaN: before the next kidnap, never)
};

// The response at each kidnap of 'drive', from the estimates' position
// error 'error_m' (m) and confidence per step of drive.steps; 'segment' as
// given to SpliceKidnaps.
std::vector<KidnapResponse> MeasureKidnapResponses(const KidnappedDrive& drive,
                                                   const std::vector<double>& error_m,
                                                   const std::vector<double>& confidence,
                                                   size_t segment,
                                                   const KidnapResponseOptions& options = {});

}  // namespace annloc

#endif  // ANNLOC_LEARNED_KIDNAP_RESPONSE_H_
