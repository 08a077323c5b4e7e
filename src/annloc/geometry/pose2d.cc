#include "annloc/geometry/pose2d.h"

#include <cstdio>
#include <ostream>

namespace annloc {

std::string Pose2D::DebugString() const {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "{x: %.4f, y: %.4f, theta: %.4f}", x, y, theta);
  return buf;
}

std::ostream& operator<<(std::ostream& os, const Pose2D& p) { return os << p.DebugString(); }

}  // namespace annloc
