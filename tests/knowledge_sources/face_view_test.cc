#include "knowledge_sources/range/face_view.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/angles.h"

namespace aex::knowledge_sources::range {
namespace {

using geometry::Vec3;

// Table readings 1 mm apart, with `noise_m` on x and y, between a model's side at x = 0 (facing
// +x) and the foot of a face the model misses: the line through (-depth_m, 0) turned `turn_deg`
// about the vertical from the side, y in [-15, 15] mm.
std::vector<Vec3> Sliver(double depth_m, double turn_deg, double noise_m = 0) {
  const double t = geometry::Radians(turn_deg);
  const Vec3 out(std::cos(t), std::sin(t), 0);
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, noise_m);
  std::vector<Vec3> readings;
  for (double y = -0.015; y <= 0.015 + 1e-9; y += 0.001) {
    for (double x = -0.03; x < -0.002; x += 0.001) {
      const Vec3 q(x + (noise_m > 0 ? n(rng) : 0), y + (noise_m > 0 ? n(rng) : 0), 0);
      if (q.dot(out) >= -depth_m) readings.push_back(q);
    }
  }
  return readings;
}

TEST(FootOfMissingFaceTest, TheLineThatBoundsTheReadingsOnTheObjectsSideIsTheFoot) {
  for (const double turn : {-35.0, -12.0, 0.0, 20.0, 50.0}) {
    const std::optional<FootLine> f = FootOfMissingFace(Sliver(0.012, turn), 0);
    ASSERT_TRUE(f.has_value()) << turn;
    EXPECT_NEAR(geometry::Degrees(f->azimuth_rad), turn, 1.0) << turn;
    EXPECT_GE(f->readings, 8) << turn;
    // Its ends lie on the foot, 12 mm behind the side where it crosses y = 0.
    const Vec3 out(std::cos(f->azimuth_rad), std::sin(f->azimuth_rad), 0);
    EXPECT_NEAR(f->a.dot(out), -0.012, 0.0015) << turn;
    EXPECT_NEAR(f->b.dot(out), -0.012, 0.0015) << turn;
    EXPECT_GT((f->b - f->a).norm(), 0.008) << turn;
  }
}

TEST(FootOfMissingFaceTest, NoisyReadingsStillGiveTheFootsDirection) {
  const std::optional<FootLine> f = FootOfMissingFace(Sliver(0.012, 25, 0.0002), 0);
  ASSERT_TRUE(f.has_value());
  EXPECT_NEAR(geometry::Degrees(f->azimuth_rad), 25, 3.0);
}

TEST(FootOfMissingFaceTest, AzimuthIsTheSidesPlusTheTurn) {
  // The same sliver seen about a side facing +y: every reading turned 90 deg.
  std::vector<Vec3> turned;
  for (const Vec3& q : Sliver(0.012, 20)) turned.emplace_back(-q.y(), q.x(), 0);
  const std::optional<FootLine> f = FootOfMissingFace(turned, M_PI / 2);
  ASSERT_TRUE(f.has_value());
  EXPECT_NEAR(geometry::Degrees(f->azimuth_rad), 110, 1.0);
}

TEST(FootOfMissingFaceTest, TooFewReadingsOrTooShortALineIsNoFoot) {
  EXPECT_FALSE(FootOfMissingFace({}, 0).has_value());
  // Five readings on a line: fewer than eight.
  std::vector<Vec3> few;
  for (int i = 0; i < 5; ++i) few.emplace_back(-0.01, 0.002 * i, 0);
  EXPECT_FALSE(FootOfMissingFace(few, 0).has_value());
  // Twenty readings, but within 5 mm along the line: shorter than 8 mm.
  std::vector<Vec3> short_line;
  for (int i = 0; i < 20; ++i) short_line.emplace_back(-0.01 - 0.0002 * (i % 2), 0.00025 * i, 0);
  EXPECT_FALSE(FootOfMissingFace(short_line, 0).has_value());
  // Directions farther from the side than allowed are not tried: a foot turned 60 deg is not
  // found with at most 30 allowed (what is found, if anything, is within 30).
  FootOptions narrow;
  narrow.max_turn_rad = geometry::Radians(30);
  const std::optional<FootLine> f = FootOfMissingFace(Sliver(0.012, 60), 0, narrow);
  EXPECT_TRUE(!f || std::abs(geometry::Degrees(f->azimuth_rad)) <= 30.0 + 1e-9);
}

}  // namespace
}  // namespace aex::knowledge_sources::range
