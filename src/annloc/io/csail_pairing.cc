#include "annloc/io/csail_pairing.h"

#include <cmath>
#include <cstdio>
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
    p.line = line_no;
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

void CheckCsailPairing(const std::vector<CsailPair>& pairs, const std::filesystem::path& path,
                       const CarmenLog& raw, const std::string& raw_name, double tolerance_m,
                       double tolerance_rad) {
  std::vector<const CarmenLaser*> front;
  for (const CarmenLaser& l : raw.lasers) {
    if (l.kind != CarmenLaser::Kind::kRlaser) front.push_back(&l);
  }
  for (const CsailPair& p : pairs) {
    const std::string where = path.string() + ":" + std::to_string(p.line) + ": ";
    if (static_cast<size_t>(p.raw_index) >= front.size()) {
      throw InputError(where + "raw scan " + std::to_string(p.raw_index) + ", but '" + raw_name +
                       "' has " + std::to_string(front.size()) +
                       " front-laser scans (is it the raw log of this pairing?)");
    }
    const CarmenLaser& l = *front[static_cast<size_t>(p.raw_index)];
    const Pose2D& o = l.odom;
    const Pose2D& q = p.raw_odometry;
    const double dtheta = NormalizeAngle(o.theta - q.theta);
    if (!l.has_pose || std::hypot(o.x - q.x, o.y - q.y) > tolerance_m ||
        std::abs(dtheta) > tolerance_rad) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "raw odometry (%.6f, %.6f, %.6f) differs from scan %d of '%s' (line %d: "
                    "%.6f, %.6f, %.6f)",
                    q.x, q.y, q.theta, p.raw_index, raw_name.c_str(), l.stamp.line, o.x, o.y,
                    o.theta);
      throw InputError(where + buf + " (is it the raw log of this pairing?)");
    }
  }
}

}  // namespace annloc::io
