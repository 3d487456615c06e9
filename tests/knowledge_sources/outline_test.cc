#include "knowledge_sources/range/outline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/angles.h"
#include "geometry/polygon.h"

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

TEST(LineStepsTest, AJumpIsAStepTowardTheLowSideAGentleSlopeIsNone) {
  // Along x: the table, a block 20 mm high from 10 to 25 mm with a dropout at its far side,
  // then a ramp rising 0.5 mm a reading.
  std::vector<Vec2> heights;
  std::vector<geometry::Vec3> points;
  for (int i = 0; i <= 60; ++i) {
    const double s = 0.001 * i;
    if (i == 26) continue;  // no return at the block's far edge
    const double z = (i >= 10 && i <= 25) ? 0.02 : i > 40 ? 0.0005 * (i - 40) : 0.0;
    heights.emplace_back(s, z);
    points.emplace_back(0.1 + s, 0.2, z);
  }
  const std::vector<HeightStep> steps = LineSteps(heights, points);
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_NEAR(steps[0].at.x(), 0.1095, 1e-9);  // between the readings at 9 and 10 mm
  EXPECT_NEAR(steps[0].toward.x(), -1, 1e-9);  // down toward the start of the line
  EXPECT_NEAR(steps[0].high_z, 0.02, 1e-9);
  EXPECT_NEAR(steps[0].low_z, 0, 1e-9);
  EXPECT_NEAR(steps[1].at.x(), 0.126, 1e-9);  // across the dropout, 25 to 27 mm
  EXPECT_NEAR(steps[1].toward.x(), 1, 1e-9);
  // A gap wider than 8 mm is no step: nothing is known of what lies in it.
  std::vector<Vec2> apart = {{0, 0.02}, {0.009, 0}};
  std::vector<geometry::Vec3> at = {{0, 0, 0.02}, {0.009, 0, 0}};
  EXPECT_TRUE(LineSteps(apart, at).empty());
}

// The steps the coarse scans find on a U 30 mm high, turned by `deg`: its outline (arms 18 mm
// wide and 30 mm long, a channel 24 mm wide and 22 mm deep), lines 6.35 mm apart along x and
// along y, a reading every millimetre, 0.2 mm of noise in height.
std::vector<HeightStep> ScannedU(double deg, std::vector<Vec2>* outline) {
  const Eigen::Rotation2Dd turn(geometry::Radians(deg));
  const std::vector<Vec2> local = {{-0.03, -0.02}, {0.03, -0.02},   {0.03, 0.02},
                                   {0.012, 0.02},  {0.012, -0.002}, {-0.012, -0.002},
                                   {-0.012, 0.02}, {-0.03, 0.02}};
  for (const Vec2& v : local) outline->push_back(turn * v);
  const geometry::Polygon2 u(*outline);
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0, 0.0002);
  std::vector<HeightStep> steps;
  for (int axis = 0; axis < 2; ++axis) {
    for (double across = -0.045; across <= 0.045; across += 0.00635) {
      std::vector<Vec2> heights;
      std::vector<geometry::Vec3> points;
      for (double at = -0.045; at <= 0.045; at += 0.001) {
        const Vec2 p = axis == 0 ? Vec2(at, across) : Vec2(across, at);
        const double z = (u.Contains(p) ? 0.03 : 0.0) + noise(rng);
        heights.emplace_back(at + 0.045, z);
        points.emplace_back(p.x(), p.y(), z);
      }
      for (const HeightStep& s : LineSteps(heights, points)) steps.push_back(s);
    }
  }
  return steps;
}

// The three walls of the U's channel come out as walls inside the outline's hull, each along
// its true line (middle within 1.5 mm, facing within 8 deg of its normal, the way into the
// channel), 30 mm high; every other wall found is one of the outline's outer sides.
TEST(WallsFromStepsTest, TheChannelOfAUIsThreeWallsFacingIntoIt) {
  for (const double deg : {0.0, 17.0, 40.0, 63.0, 81.0, 128.0}) {
    std::vector<Vec2> outline;
    const std::vector<HeightStep> steps = ScannedU(deg, &outline);
    const std::vector<Wall> walls = WallsFromSteps(steps);
    // The channel's sides: from outline vertex 3 to 4, 4 to 5 and 5 to 6.
    std::vector<bool> found(3, false);
    for (const Wall& w : walls) {
      double outer = 1e9;
      for (size_t i : {0, 1, 2, 6, 7}) {
        outer = std::min(outer, geometry::SegmentDistance(w.Middle(), outline[i],
                                                          outline[(i + 1) % outline.size()]));
      }
      if (outer < 0.002) continue;
      bool matched = false;
      for (int k = 0; k < 3; ++k) {
        const Vec2 a = outline[3 + k], b = outline[4 + k];
        const Vec2 d = (b - a).normalized(), n(d.y(), -d.x());  // counter-clockwise: out
        if (geometry::SegmentDistance(w.Middle(), a, b) < 0.0015 &&
            w.outward.dot(n) > std::cos(geometry::Radians(8))) {
          EXPECT_FALSE(found[k]) << deg << " deg: wall " << k << " found twice";
          found[k] = matched = true;
          EXPECT_NEAR(w.top_z - w.floor_z, 0.03, 0.001);
        }
      }
      EXPECT_TRUE(matched) << deg << " deg: a wall at (" << w.Middle().transpose() << ") facing ("
                           << w.outward.transpose() << ") is no side";
    }
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(found[k]) << deg << " deg: wall " << k << " missed";
  }
}

}  // namespace
}  // namespace aex::knowledge_sources::range
