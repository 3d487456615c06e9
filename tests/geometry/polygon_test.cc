#include "geometry/polygon.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "geometry/box.h"
#include "geometry/polyhedron.h"

namespace aex::geometry {
namespace {

// The base polygon of the reference's experiment 1 block, in metres.
Polygon2 Quad() { return Polygon2({{0, 0}, {0.07, 0}, {0.06, 0.05}, {0, 0.04}}); }

TEST(PolygonTest, AreaCentroidOrientation) {
  Polygon2 square({{0, 0}, {0.02, 0}, {0.02, 0.02}, {0, 0.02}});
  EXPECT_DOUBLE_EQ(square.SignedArea(), 4e-4);
  EXPECT_TRUE(square.IsCounterClockwise());
  EXPECT_FALSE(square.Reversed().IsCounterClockwise());
  EXPECT_TRUE(square.Centroid().isApprox(Vec2(0.01, 0.01), 1e-12));
  EXPECT_DOUBLE_EQ(square.Perimeter(), 0.08);
  // Shoelace by hand for the quad: 0.5 * (0*0 - 0.07*0 + 0.07*0.05 - 0.06*0 + 0.06*0.04 -
  // 0*0.05 + 0 - 0) = 0.5 * (0.0035 + 0.0024) = 0.00295.
  EXPECT_NEAR(Quad().Area(), 0.00295, 1e-15);
}

// A polygon in space: the quad's area wherever it stands, turned 40 deg about x and moved off
// the origin, in either order of its corners; an L, not convex, in a vertical plane.
TEST(PolygonTest, TheAreaOfAPolygonInSpace) {
  const Eigen::AngleAxisd turn(0.698, Vec3::UnitX());
  const Polygon2 flat = Quad();
  std::vector<Vec3> quad;
  for (const Vec2& v : flat.vertices())
    quad.push_back(turn * Vec3(v.x(), v.y(), 0) + Vec3(1, 2, 3));
  EXPECT_NEAR(PolygonArea(quad), 0.00295, 1e-15);
  std::reverse(quad.begin(), quad.end());
  EXPECT_NEAR(PolygonArea(quad), 0.00295, 1e-15);
  const std::vector<Vec3> ell = {{0, 0, 0},       {0.03, 0, 0},    {0.03, 0, 0.01},
                                 {0.01, 0, 0.01}, {0.01, 0, 0.02}, {0, 0, 0.02}};
  EXPECT_NEAR(PolygonArea(ell), 0.03 * 0.01 + 0.01 * 0.01, 1e-15);
  EXPECT_EQ(PolygonArea({}), 0.0);
}

TEST(PolygonTest, SimpleConvexAndContains) {
  EXPECT_TRUE(Quad().IsSimple());
  EXPECT_TRUE(Quad().IsConvex());
  // An L shape: simple, not convex.
  Polygon2 ell({{0, 0}, {0.04, 0}, {0.04, 0.01}, {0.01, 0.01}, {0.01, 0.03}, {0, 0.03}});
  EXPECT_TRUE(ell.IsSimple());
  EXPECT_FALSE(ell.IsConvex());
  EXPECT_TRUE(ell.Contains(Vec2(0.005, 0.02)));
  EXPECT_FALSE(ell.Contains(Vec2(0.03, 0.02)));
  // A bow tie crosses itself.
  Polygon2 bow({{0, 0}, {0.02, 0.02}, {0.02, 0}, {0, 0.02}});
  EXPECT_FALSE(bow.IsSimple());
  // A spike that folds back on its own edge.
  Polygon2 fold({{0, 0}, {0.02, 0}, {0.01, 0}, {0.01, 0.02}});
  EXPECT_FALSE(fold.IsSimple());
  // Fewer than three points, or all collinear.
  EXPECT_FALSE(Polygon2({{0, 0}, {1, 1}}).IsSimple());
  EXPECT_FALSE(Polygon2({{0, 0}, {1, 1}, {2, 2}}).IsSimple());
}

TEST(BoxTest, ExtendContainsIntersect) {
  Box3 empty;
  EXPECT_TRUE(empty.empty());
  EXPECT_EQ(empty.Measure(), 0.0);
  Box3 b;
  b.Extend(Vec3(0.1, 0.2, 0.0));
  b.Extend(Vec3(0.0, 0.0, 0.05));
  EXPECT_FALSE(b.empty());
  EXPECT_TRUE(b.Size().isApprox(Vec3(0.1, 0.2, 0.05)));
  EXPECT_NEAR(b.Measure(), 0.001, 1e-15);
  EXPECT_TRUE(b.Contains(Vec3(0.05, 0.1, 0.05)));
  EXPECT_FALSE(b.Contains(Vec3(0.05, 0.1, 0.051)));
  EXPECT_TRUE(b.Contains(Vec3(0.05, 0.1, 0.051), 0.002));
  Box3 other(Vec3(0.05, 0.15, -1), Vec3(1, 1, 1));
  EXPECT_TRUE(b.Intersects(other));
  EXPECT_TRUE(b.Intersection(other).Size().isApprox(Vec3(0.05, 0.05, 0.05)));
  EXPECT_FALSE(b.Intersects(Box3(Vec3(2, 2, 2), Vec3(3, 3, 3))));
  Box2 flat = Quad().Bounds();
  EXPECT_TRUE(flat.max().isApprox(Vec2(0.07, 0.05)));
  EXPECT_TRUE(flat.Inflated(0.01).min().isApprox(Vec2(-0.01, -0.01)));
}

TEST(ConvexHullTest, TheHullIsCounterClockwiseAndDropsInnerAndCollinearPoints) {
  const std::vector<Vec2> hull =
      ConvexHull({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {1, 0.5}, {0, 1}, {0, 1}, {1, 1}});
  ASSERT_EQ(hull.size(), 4u);
  double area2 = 0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Vec2& p = hull[i];
    const Vec2& q = hull[(i + 1) % hull.size()];
    area2 += p.x() * q.y() - q.x() * p.y();
  }
  EXPECT_NEAR(area2, 4.0, 1e-12);  // twice the area, positive: counter-clockwise
  EXPECT_EQ(ConvexHull({{1, 1}, {1, 1}}).size(), 1u);
}

// Inside the hull, or within the margin of its edges; a hull of one point is a disc of the
// margin's radius, one of two a rounded segment.
TEST(NearConvexHullTest, InsideOrWithinTheMarginOfTheHull) {
  const std::vector<Vec2> square = ConvexHull({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  EXPECT_TRUE(NearConvexHull(square, {0.5, 0.5}, 0));
  EXPECT_TRUE(NearConvexHull(square, {1.05, 0.5}, 0.1));
  EXPECT_FALSE(NearConvexHull(square, {1.2, 0.5}, 0.1));
  EXPECT_TRUE(NearConvexHull({{0, 0}}, {0.06, 0.08}, 0.1));
  EXPECT_FALSE(NearConvexHull({{0, 0}}, {0.1, 0.1}, 0.1));
  EXPECT_TRUE(NearConvexHull({{0, 0}, {1, 0}}, {0.5, 0.09}, 0.1));
  EXPECT_FALSE(NearConvexHull({}, {0, 0}, 1));
}

TEST(MinAreaExtentTest, ABarTurnedAnyWayAnLAndAT) {
  // A 60 x 20 bar turned 25 deg: its own length and width, not the axes'.
  std::vector<Vec2> bar;
  const double a = 25 * M_PI / 180;
  const Vec2 u(std::cos(a), std::sin(a)), v(-std::sin(a), std::cos(a));
  for (const Vec2& c : {Vec2(-30, -10), Vec2(30, -10), Vec2(30, 10), Vec2(-30, 10)})
    bar.push_back(c.x() * u + c.y() * v + Vec2(5, -7));
  Extent e = MinAreaExtent(bar);
  EXPECT_NEAR(e.length, 60, 1e-9);
  EXPECT_NEAR(e.width, 20, 1e-9);
  // An L 50 x 45 and a T 60 x 52: the sides of their bounding rectangles.
  e = MinAreaExtent({{0, 0}, {50, 0}, {50, 14}, {14, 14}, {14, 45}, {0, 45}});
  EXPECT_NEAR(e.length, 50, 1e-9);
  EXPECT_NEAR(e.width, 45, 1e-9);
  e = MinAreaExtent({{-6, -30}, {6, -30}, {6, 10}, {30, 10}, {30, 22}, {-30, 22}, {-30, 10}});
  EXPECT_NEAR(e.length, 60, 1e-9);
  EXPECT_NEAR(e.width, 52, 1e-9);
  EXPECT_EQ(MinAreaExtent({}).length, 0);
}

TEST(FitLineTest, PointsAlongALineGiveItsMiddleAndDirection) {
  // Points along a line at 30 deg through (2, 1), off it by +-0.01 in turn.
  const Vec2 d(std::cos(M_PI / 6), std::sin(M_PI / 6)), n(-d.y(), d.x());
  std::vector<Vec2> points;
  for (int i = -5; i <= 5; ++i) points.push_back(Vec2(2, 1) + i * d + (i % 2 ? 0.01 : -0.01) * n);
  const FittedLine line = FitLine(points);
  EXPECT_NEAR(std::abs(line.direction.dot(d)), 1.0, 1e-6);
  EXPECT_NEAR(line.direction.norm(), 1.0, 1e-12);
  EXPECT_NEAR(n.dot(line.point - Vec2(2, 1)), 0.0, 0.01);
  EXPECT_NEAR(d.dot(line.point - Vec2(2, 1)), 0.0, 1e-9);
}

}  // namespace
}  // namespace aex::geometry
