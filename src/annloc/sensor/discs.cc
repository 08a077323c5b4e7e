#include "annloc/sensor/discs.h"

#include <algorithm>
#include <cmath>

#include "annloc/geometry/pose2d.h"

namespace annloc {

double RayDiscDistance(const Eigen::Vector2d& origin, double dx, double dy, const Disc& disc) {
  const Eigen::Vector2d d = disc.center - origin;
  const double c = d.squaredNorm() - disc.radius * disc.radius;
  if (c <= 0) return 0.0;
  // |origin + t u - center|^2 = r^2  <=>  t^2 - 2 b t + c = 0 with b = u . d.
  const double b = d.x() * dx + d.y() * dy;
  if (b <= 0) return -1.0;
  const double disc2 = b * b - c;
  if (disc2 < 0) return -1.0;
  return b - std::sqrt(disc2);
}

void OccludeByDiscs(const Eigen::Vector2d& origin, double heading, double angle_min,
                    double angle_increment, int beams, std::span<const Disc> discs,
                    double* ranges) {
  if (beams <= 0) return;
  // Directions are stepped by a rotation through one beam increment, so each
  // disc costs one sin/cos pair rather than one per beam it covers.
  const double ci = std::cos(angle_increment), si = std::sin(angle_increment);
  double farthest = 0.0;
  for (int j = 0; j < beams; ++j) farthest = std::max(farthest, ranges[j]);
  for (const Disc& disc : discs) {
    const Eigen::Vector2d d = disc.center - origin;
    const double dist = d.norm();
    if (dist <= disc.radius) {
      std::fill(ranges, ranges + beams, 0.0);
      return;
    }
    // A disc no nearer than every beam's reading cannot shorten one.
    if (dist - disc.radius >= farthest) continue;
    // Beams whose angle lies within the disc's half-angle asin(r / dist) of
    // its bearing, one beam of margin on each side for rounding; the bearing
    // is taken in [0, 2 pi) from beam 0 and a turn either side of it, so a
    // disc straddling the fan's start is found at both ends. The intersection
    // test itself is exact, so testing a beam twice or one too many is harmless.
    const double half = std::asin(disc.radius / dist);
    double rel = NormalizeAngle(std::atan2(d.y(), d.x()) - heading - angle_min);
    if (rel < 0) rel += 2 * kPi;
    for (const double shift : {0.0, -2 * kPi, 2 * kPi}) {
      const int lo =
          std::max(0, static_cast<int>(std::floor((rel + shift - half) / angle_increment)) - 1);
      const int hi = std::min(
          beams - 1, static_cast<int>(std::ceil((rel + shift + half) / angle_increment)) + 1);
      if (lo > hi) continue;
      const double a = heading + angle_min + lo * angle_increment;
      double dx = std::cos(a), dy = std::sin(a);
      for (int j = lo; j <= hi; ++j) {
        const double t = RayDiscDistance(origin, dx, dy, disc);
        if (t >= 0 && t < ranges[j]) ranges[j] = t;
        const double nx = dx * ci - dy * si;
        dy = dx * si + dy * ci;
        dx = nx;
      }
    }
  }
}

}  // namespace annloc
