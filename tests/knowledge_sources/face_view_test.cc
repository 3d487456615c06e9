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

// A box as a solid: the half-spaces of its six sides.
Solid BoxSolid(const Vec3& lo, const Vec3& hi) {
  Solid s;
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 n = Vec3::Zero();
    n[axis] = 1;
    s.push_back(*geometry::Plane::Create(n, hi[axis]));
    s.push_back(*geometry::Plane::Create(-n, -lo[axis]));
  }
  return s;
}

// The beam at the wrist's limit (30 deg below the horizontal) coming from azimuth `deg`.
Vec3 BeamFrom(double deg) {
  const double a = geometry::Radians(deg), down = geometry::Radians(30);
  return -Vec3(std::cos(down) * std::cos(a), std::cos(down) * std::sin(a), std::sin(down));
}

TEST(ClearShareTest, ANeighbourInFrontOfAnUndercutBlocksTheLookFromItsSideOnly) {
  // An undercut 10 mm wide and tall at x = 0, facing +x and 30 deg down; a neighbour 40 mm
  // tall 20-50 mm in front of it, 30 mm wide.
  FaceToView face;
  face.normal = Vec3(std::cos(geometry::Radians(30)), 0, -0.5);
  face.point = Vec3(0, 0, 0.005);
  for (const Vec3& c : {Vec3(0.003, -0.005, 0), Vec3(0.003, 0.005, 0), Vec3(-0.003, 0.005, 0.01),
                        Vec3(-0.003, -0.005, 0.01)})
    face.corners.push_back(c);
  const std::vector<Solid> neighbour = {BoxSolid(Vec3(0.02, -0.015, 0), Vec3(0.05, 0.015, 0.04))};
  // From straight in front the way back runs through the neighbour (at 20-50 mm it is 12-29 mm
  // up); from 60 deg aside it passes beside it.
  EXPECT_EQ(ClearShare(face, BeamFrom(0), neighbour, 0.14), 0.0);
  EXPECT_EQ(ClearShare(face, BeamFrom(60), neighbour, 0.14), 1.0);
  EXPECT_EQ(ClearShare(face, BeamFrom(-60), neighbour, 0.14), 1.0);
  // Nothing else standing: every way is clear; a neighbour lower than the way passes under it.
  EXPECT_EQ(ClearShare(face, BeamFrom(0), {}, 0.14), 1.0);
  const std::vector<Solid> low = {BoxSolid(Vec3(0.02, -0.015, 0), Vec3(0.05, 0.015, 0.008))};
  EXPECT_EQ(ClearShare(face, BeamFrom(0), low, 0.14), 1.0);
  // A way only 15 mm long does not reach the neighbour.
  EXPECT_EQ(ClearShare(face, BeamFrom(0), neighbour, 0.015), 1.0);
}

TEST(ClearShareTest, ANeighbourHidingPartOfTheFaceBlocksThoseSamplesOnly) {
  // A face 40 mm wide facing +x, seen level-ish from its front; a post in front of its one half.
  FaceToView face;
  face.normal = Vec3::UnitX();
  face.point = Vec3(0, 0, 0.02);
  for (const Vec3& c :
       {Vec3(0, -0.02, 0.01), Vec3(0, 0.02, 0.01), Vec3(0, 0.02, 0.03), Vec3(0, -0.02, 0.03)})
    face.corners.push_back(c);
  const std::vector<Solid> post = {BoxSolid(Vec3(0.03, 0.005, 0), Vec3(0.05, 0.04, 0.1))};
  // The corners at y = +15 mm (two of five samples) are behind the post.
  EXPECT_NEAR(ClearShare(face, BeamFrom(0), post, 0.14), 3.0 / 5.0, 1e-12);
}

TEST(CutOfTheModelTest, ThePlaneThroughAFootCutsTheFaceItWouldMakeOffTheModel) {
  // A cube 40 mm on a side on the table (z = 0), its side at x = 20 mm; a face suspected with its
  // foot on the table 10 mm inside that side, facing +x and 30 deg down.
  const double h = 0.02;
  std::vector<geometry::Plane> cube;
  for (const Vec3& n : {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0)})
    cube.push_back(*geometry::Plane::Create(n, h));
  cube.push_back(*geometry::Plane::Create(Vec3::UnitZ(), 2 * h));
  const Vec3 normal(std::cos(geometry::Radians(30)), 0, -0.5);
  const Vec3 foot(0.01, 0, 0);
  const geometry::Box3 around(Vec3(-h, -h, 0), Vec3(h, h, 2 * h));
  const std::vector<Vec3> cut =
      CutOfTheModel(cube, 0, *geometry::Plane::Create(normal, normal.dot(foot)), around);
  // It rises from the foot to the side: 10 mm in x over tan 60 deg x 10 = 17.3 mm up, across
  // the cube's 40 mm.
  ASSERT_EQ(cut.size(), 4u);
  double top = 0;
  for (const Vec3& c : cut) {
    EXPECT_NEAR(normal.dot(c - foot), 0, 1e-9);
    EXPECT_NEAR(std::abs(c.y()), h, 1e-9);
    top = std::max(top, c.z());
  }
  EXPECT_NEAR(top, 0.01 * std::tan(geometry::Radians(60)), 1e-9);
  // A plane outside the model cuts nothing off.
  EXPECT_TRUE(
      CutOfTheModel(cube, 0, *geometry::Plane::Create(Vec3::UnitX(), 0.03), around).empty());
}

}  // namespace
}  // namespace aex::knowledge_sources::range
