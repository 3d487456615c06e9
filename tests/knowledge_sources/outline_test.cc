#include "knowledge_sources/range/outline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/angles.h"

namespace aex::knowledge_sources::range {
namespace {

using geometry::ConvexHull;

using geometry::Vec2;

// Points the coarse scans would measure on a 50 x 40 mm top turned by `deg`: lines 6.35 mm
// apart along x and along y, a reading every millimetre, with 0.3 mm of noise.
std::vector<Vec2> ScannedRectangle(double deg) {
  const double a = geometry::Radians(deg);
  const Eigen::Rotation2Dd turn(a);
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 0.0003);
  std::vector<Vec2> out;
  for (int axis = 0; axis < 2; ++axis) {
    for (double across = -0.04; across <= 0.04; across += 0.00635) {
      for (double at = -0.04; at <= 0.04; at += 0.001) {
        const Vec2 p = axis == 0 ? Vec2(at, across) : Vec2(across, at);
        const Vec2 local = turn.inverse() * p;
        if (std::abs(local.x()) <= 0.025 && std::abs(local.y()) <= 0.02)
          out.push_back(p + Vec2(n(rng), n(rng)));
      }
    }
  }
  return out;
}

TEST(OutlineTest, TooFewPointsHaveNoSides) {
  EXPECT_TRUE(OutlineSides(ConvexHull({{0, 0}, {1, 1}})).empty());
}

TEST(OutlineTest, ATurnedScannedRectangleHasFourSidesAlongItsEdges) {
  for (double deg : {0.0, 20.0, 45.0, 70.0}) {
    const std::vector<OutlineSide> sides = OutlineSides(ConvexHull(ScannedRectangle(deg)));
    ASSERT_EQ(sides.size(), 4u) << deg << " deg";
    for (const OutlineSide& s : sides) {
      // Each side parallel to an edge of the rectangle within 4 deg, pointing out of it, and
      // along most of that edge (the hull cuts the corners between lines); the cut corners
      // are no sides.
      const double angle = geometry::Degrees(std::atan2(s.direction.y(), s.direction.x())) - deg;
      const double off = std::abs(std::remainder(angle, 90.0));
      EXPECT_LT(off, 4.0) << deg << " deg: side at " << angle;
      EXPECT_GT(s.outward.dot(s.Middle()), 0.0);
      EXPECT_NEAR(s.direction.dot(s.outward), 0.0, 1e-12);
      const bool long_edge = std::abs(std::remainder(angle, 180.0)) < 45;
      EXPECT_GT(s.length_m, 0.6 * (long_edge ? 0.05 : 0.04)) << deg << " deg: side at " << angle;
    }
  }
}

}  // namespace
}  // namespace aex::knowledge_sources::range
