#ifndef ANNLOC_GEOMETRY_POLYGON_H_
#define ANNLOC_GEOMETRY_POLYGON_H_

#include <vector>

#include "Eigen/Core"

namespace annloc {

// A simple polygon (vertices in order, either orientation, not closed: the
// last vertex joins the first). Coordinates in metres.
struct Polygon {
  std::vector<Eigen::Vector2d> vertices;

  // Even-odd rule; points exactly on an edge may fall either way.
  bool Contains(const Eigen::Vector2d& p) const;
  // Signed area (positive when counter-clockwise), m^2.
  double SignedArea() const;
  double Area() const;
  Eigen::Vector2d Centroid() const;
  // Smallest distance from 'p' to the boundary (m).
  double DistanceToBoundary(const Eigen::Vector2d& p) const;
  // Axis-aligned bounding box.
  Eigen::Vector2d Min() const;
  Eigen::Vector2d Max() const;
};

// Distance from point 'p' to the segment [a, b].
double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                            const Eigen::Vector2d& b);

}  // namespace annloc

#endif  // ANNLOC_GEOMETRY_POLYGON_H_
