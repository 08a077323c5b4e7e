#include "annloc/io/csail_pairing.h"

#include <fstream>
#include <sstream>
#include <string>

#include "annloc/common/error.h"

namespace annloc::io {

std::vector<CsailPair> ReadCsailPairing(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot read '" + path.string() + "'");
  std::vector<CsailPair> out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    CsailPair p;
    ss >> p.corrected_index >> p.raw_index >> p.ipc_time >> p.logger_time >> p.raw_odometry.x >>
        p.raw_odometry.y >> p.raw_odometry.theta >> p.corrected.x >> p.corrected.y >>
        p.corrected.theta;
    std::string extra;
    if (!ss || (ss >> extra) || !p.raw_odometry.IsFinite() || !p.corrected.IsFinite()) {
      throw InputError(path.string() + ":" + std::to_string(line_no) +
                       ": expected 10 numbers (corrected_scan_idx raw_scan_idx ipc_time "
                       "logger_time raw_x raw_y raw_theta corrected_x corrected_y "
                       "corrected_theta)");
    }
    if (!out.empty() &&
        (p.corrected_index <= out.back().corrected_index || p.raw_index <= out.back().raw_index)) {
      throw InputError(path.string() + ":" + std::to_string(line_no) +
                       ": scan indices must increase");
    }
    if (p.corrected_index < 0 || p.raw_index < 0) {
      throw InputError(path.string() + ":" + std::to_string(line_no) + ": negative index");
    }
    out.push_back(p);
  }
  if (out.empty()) throw InputError(path.string() + ": no pairs");
  return out;
}

}  // namespace annloc::io
