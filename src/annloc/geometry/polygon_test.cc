#include "annloc/geometry/polygon.h"

#include "gtest/gtest.h"

namespace annloc {
namespace {

Polygon LShape() { return Polygon{{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}}; }

TEST(PolygonTest, ContainsLShape) {
  const Polygon p = LShape();
  EXPECT_TRUE(p.Contains({0.5, 0.5}));
  EXPECT_TRUE(p.Contains({0.5, 1.5}));
  EXPECT_TRUE(p.Contains({1.5, 0.5}));
  EXPECT_FALSE(p.Contains({1.5, 1.5}));
  EXPECT_FALSE(p.Contains({-0.1, 0.5}));
}

TEST(PolygonTest, AreaCentroidDistance) {
  const Polygon p = LShape();
  EXPECT_DOUBLE_EQ(p.Area(), 3.0);
  EXPECT_GT(p.SignedArea(), 0);
  const Eigen::Vector2d c = Polygon{{{0, 0}, {2, 0}, {2, 2}, {0, 2}}}.Centroid();
  EXPECT_NEAR(c.x(), 1, 1e-12);
  EXPECT_NEAR(c.y(), 1, 1e-12);
  EXPECT_NEAR(p.DistanceToBoundary({0.5, 0.5}), 0.5, 1e-12);
  EXPECT_NEAR(p.DistanceToBoundary({1.5, 1.5}), 0.5, 1e-12);
}

}  // namespace
}  // namespace annloc
