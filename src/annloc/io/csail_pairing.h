#ifndef ANNLOC_IO_CSAIL_PAIRING_H_
#define ANNLOC_IO_CSAIL_PAIRING_H_

// The pairing of a corrected CARMEN log's scans with a raw log's (as MIT
// CSAIL ships, csail-corrected-to-raw.txt): one row per scan both logs
// hold, 10 numbers:
//   corrected_scan_idx raw_scan_idx ipc_time logger_time
//   raw_x raw_y raw_theta corrected_x corrected_y corrected_theta
// Indices are 0-based among each log's front-laser scans; '#' lines are
// comments.

#include <filesystem>
#include <vector>

#include "annloc/geometry/pose2d.h"

namespace annloc::io {

struct CsailPair {
  int corrected_index = 0;   // 0-based FLASER index in the corrected log
  int raw_index = 0;         // 0-based FLASER index in the raw log
  double ipc_time = 0.0;     // s (Unix)
  double logger_time = 0.0;  // s since the start of logging
  Pose2D raw_odometry;       // odometry frame (m, rad)
  Pose2D corrected;          // map frame of the corrected log (m, rad)
};
// Reads the pairing (indices increasing). Throws InputError "path:line:
// ..." on a malformed row, "path: no pairs" for none.
std::vector<CsailPair> ReadCsailPairing(const std::filesystem::path& path);

}  // namespace annloc::io

#endif  // ANNLOC_IO_CSAIL_PAIRING_H_
