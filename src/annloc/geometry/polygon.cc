#include "annloc/geometry/polygon.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace annloc {

bool Polygon::Contains(const Eigen::Vector2d& p) const {
  bool inside = false;
  const size_t n = vertices.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = vertices[i];
    const Eigen::Vector2d& b = vertices[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

double Polygon::SignedArea() const {
  double a = 0;
  const size_t n = vertices.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    a += vertices[j].x() * vertices[i].y() - vertices[i].x() * vertices[j].y();
  }
  return 0.5 * a;
}

double Polygon::Area() const { return std::abs(SignedArea()); }

Eigen::Vector2d Polygon::Centroid() const {
  const double area = SignedArea();
  if (std::abs(area) < 1e-12) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& v : vertices) c += v;
    return vertices.empty() ? c : Eigen::Vector2d(c / vertices.size());
  }
  double cx = 0, cy = 0;
  const size_t n = vertices.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const double f = vertices[j].x() * vertices[i].y() - vertices[i].x() * vertices[j].y();
    cx += (vertices[j].x() + vertices[i].x()) * f;
    cy += (vertices[j].y() + vertices[i].y()) * f;
  }
  return {cx / (6 * area), cy / (6 * area)};
}

double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                            const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0 ? (p - a).dot(ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * ab - p).norm();
}

double Polygon::DistanceToBoundary(const Eigen::Vector2d& p) const {
  double best = std::numeric_limits<double>::infinity();
  const size_t n = vertices.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    best = std::min(best, PointSegmentDistance(p, vertices[j], vertices[i]));
  }
  return best;
}

Eigen::Vector2d Polygon::Min() const {
  Eigen::Vector2d m = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  for (const auto& v : vertices) m = m.cwiseMin(v);
  return m;
}

Eigen::Vector2d Polygon::Max() const {
  Eigen::Vector2d m = Eigen::Vector2d::Constant(-std::numeric_limits<double>::infinity());
  for (const auto& v : vertices) m = m.cwiseMax(v);
  return m;
}

}  // namespace annloc
