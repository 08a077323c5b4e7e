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
#include <string>
#include <vector>

#include "annloc/geometry/pose2d.h"
#include "annloc/io/carmen.h"

namespace annloc::io {

struct CsailPair {
  int corrected_index = 0;   // 0-based FLASER index in the corrected log
  int raw_index = 0;         // 0-based FLASER index in the raw log
  double ipc_time = 0.0;     // s (Unix)
  double logger_time = 0.0;  // s since the start of logging
  Pose2D raw_odometry;       // odometry frame (m, rad)
  Pose2D corrected;          // map frame of the corrected log (m, rad)
  int line = 0;              // 1-based line of the row in its file
};
// Reads the pairing (indices increasing). Throws InputError "path:line:
// ..." on a malformed row, "path: no pairs" for none.
std::vector<CsailPair> ReadCsailPairing(const std::filesystem::path& path);

// Checks that 'pairs' (read from 'path') pair scans of the raw log 'raw'
// (read from 'raw_name'): every raw_index names one of its front-laser scans
// and that scan's odometry (odom_x odom_y odom_theta) equals the row's raw
// odometry within 'tolerance_m' and 'tolerance_rad' (the pairing prints 6
// decimals). Throws InputError "path:line: ..." naming the raw scan and the
// log otherwise.
void CheckCsailPairing(const std::vector<CsailPair>& pairs, const std::filesystem::path& path,
                       const CarmenLog& raw, const std::string& raw_name, double tolerance_m = 1e-3,
                       double tolerance_rad = 1e-3);

}  // namespace annloc::io

#endif  // ANNLOC_IO_CSAIL_PAIRING_H_
