#include "annloc/learned/kidnap_response.h"

#include <algorithm>
#include <limits>
#include <utility>

#include "annloc/common/error.h"

namespace annloc {

KidnappedDrive SpliceKidnaps(const std::vector<ScanStep>& drive, size_t segment, int kidnaps,
                             double dt, double min_jump_m) {
  const size_t seg = segment;
  KidnappedDrive out;
  std::vector<ScanStep>& steps = out.steps;
  size_t cur = 0;
  for (int k = 0; k <= kidnaps; ++k) {
    const size_t end = std::min(drive.size(), cur + seg);
    for (size_t i = cur; i < end; ++i) {
      ScanStep s = drive[i];
      if (i != cur && !steps.empty()) {
        s.odometry = steps.back().odometry * Between(drive[i - 1].odometry, drive[i].odometry);
      } else if (!steps.empty()) {
        s.odometry = steps.back().odometry;  // carried: no odometry motion
      }
      s.time = steps.empty() ? 0.0 : steps.back().time + dt;
      steps.push_back(std::move(s));
    }
    if (k == kidnaps) break;
    // Teleport to the farthest scan that leaves a whole segment.
    const Pose2D here = steps.back().truth;
    size_t best = 0;
    double bd = -1;
    for (size_t i = 0; i + seg <= drive.size(); ++i) {
      const double d = Distance(drive[i].truth, here);
      if (d > bd) {
        bd = d;
        best = i;
      }
    }
    Require(bd >= min_jump_m, "kidnap: no scan farther than min_jump_m from the robot");
    out.kidnap_at.push_back(steps.size());
    out.jump_m.push_back(bd);
    cur = best;
  }
  return out;
}

std::vector<KidnapResponse> MeasureKidnapResponses(const KidnappedDrive& drive,
                                                   const std::vector<double>& err,
                                                   const std::vector<double>& conf, size_t seg,
                                                   const KidnapResponseOptions& options) {
  const double recover_m = options.recover_m;
  const size_t recover_hold = static_cast<size_t>(options.recover_hold);
  const std::vector<size_t>& kidnap_at = drive.kidnap_at;
  std::vector<KidnapResponse> out;
  for (size_t k = 0; k < kidnap_at.size(); ++k) {
    const size_t j = kidnap_at[k];
    const size_t seg_start = j >= seg ? j - seg : 0;
    double before = 0;
    size_t nb = 0;
    for (size_t i = seg_start + (j - seg_start) / 2; i < j; ++i, ++nb) before += conf[i];
    before = nb ? before / nb : std::numeric_limits<double>::quiet_NaN();
    const size_t next_end = k + 1 < kidnap_at.size() ? kidnap_at[k + 1] : drive.steps.size();
    double mn = 1.0;
    for (size_t i = j; i < std::min(next_end, j + 3); ++i) mn = std::min(mn, conf[i]);
    double recover = std::numeric_limits<double>::quiet_NaN();
    for (size_t i = j; i + recover_hold <= next_end; ++i) {
      bool ok = true;
      for (size_t q = i; q < i + recover_hold; ++q) ok = ok && err[q] < recover_m;
      if (ok) {
        recover = static_cast<double>(i - j);
        break;
      }
    }
    double rec_conf = 0;
    size_t nr = 0;
    for (size_t i = std::min(next_end, j + 10); i < next_end; ++i, ++nr) rec_conf += conf[i];
    rec_conf = nr ? rec_conf / nr : std::numeric_limits<double>::quiet_NaN();
    KidnapResponse r;
    r.scan = j;
    r.jump_m = drive.jump_m[k];
    r.confidence_before = before;
    r.confidence_first_after = conf[j];
    r.confidence_min_after = mn;
    r.confidence_recovered = rec_conf;
    r.scans_to_recover = recover;
    out.push_back(r);
  }
  return out;
}

}  // namespace annloc
