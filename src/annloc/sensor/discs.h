#ifndef ANNLOC_SENSOR_DISCS_H_
#define ANNLOC_SENSOR_DISCS_H_

// Moving obstacles a laser sees but the map does not: people and other
// robots, each a disc in the map frame.

#include <span>

#include "Eigen/Core"

namespace annloc {

// A disc in the map frame (metres). radius > 0.
struct Disc {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
};

// Shortens the rays of a fan of evenly spaced beams to the nearest disc they
// hit. Ray i leaves 'origin' (map frame, m) at map angle heading + angle_min +
// i * angle_increment (rad, angle_increment > 0); ranges[i] (m) becomes
// min(ranges[i], t) where t >= 0 is the exact distance along the ray to the
// first point of a disc (0 when the origin lies inside one), exact up to
// rounding (a disc's beam directions are stepped by rotation from one sin/cos
// pair). Only the beams
// inside each disc's angular extent are tested, so the cost is proportional
// to the beams the discs cover, not to beams x discs.
void OccludeByDiscs(const Eigen::Vector2d& origin, double heading, double angle_min,
                    double angle_increment, int beams, std::span<const Disc> discs, double* ranges);

// The exact distance (m) along the unit direction (dx, dy) from 'origin' to
// the disc's boundary, 0 when 'origin' is inside, or a negative number when the
// ray misses it.
double RayDiscDistance(const Eigen::Vector2d& origin, double dx, double dy, const Disc& disc);

}  // namespace annloc

#endif  // ANNLOC_SENSOR_DISCS_H_
