#include "knowledge_sources/range/surface_count.h"

#include <gtest/gtest.h>

#include <random>

#include "geometry/angles.h"

namespace aex::knowledge_sources::range {
namespace {

using geometry::Vec2;
using geometry::Vec3;

// A profile along x at y = 0 from heights h(x), a reading every millimetre, with noise; NaN
// heights are readings with no return.
struct Line {
  std::vector<Vec2> heights;
  std::vector<Vec3> points;
};
template <typename F>
Line MakeLine(F h, double from, double to, double noise, uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, noise);
  Line line;
  for (double x = from; x <= to + 1e-9; x += 0.001) {
    const double z = h(x);
    if (std::isnan(z)) continue;
    const double zn = z + n(rng);
    line.heights.emplace_back(x - from, zn);
    line.points.emplace_back(x, 0.0, zn);
  }
  return line;
}

TEST(SurfaceCountTest, ABoxCrossedByALineHasItsTopAndTwoSteepSides) {
  // Table at 0, a box 30 mm tall from x = 20 to 60 mm; the vertical sides give no return.
  const Line line = MakeLine(
      [](double x) { return x > 0.0195 && x < 0.0205 ? NAN : (x > 0.02 && x < 0.06 ? 0.03 : 0.0); },
      0.0, 0.08, 0.00005);
  const LineCount c = CountLineSurfaces(line.heights, line.points, 0.001, 0.0);
  EXPECT_EQ(c.surfaces, 3);
  EXPECT_EQ(c.steps, 2);
  ASSERT_EQ(c.pieces.size(), 1u);
  EXPECT_NEAR(c.pieces[0].points.front().z(), 0.03, 0.0005);
}

TEST(SurfaceCountTest, AGableRoofHasTwoSlopesAndTwoWalls) {
  // Walls 30 mm tall at x = 10 and 60 mm, the ridge 20 mm higher at 35 mm.
  const Line line = MakeLine(
      [](double x) {
        if (x < 0.01 || x > 0.06) return 0.0;
        return 0.03 + 0.02 * (1.0 - std::abs(x - 0.035) / 0.025);
      },
      0.0, 0.07, 0.00005);
  const LineCount c = CountLineSurfaces(line.heights, line.points, 0.001, 0.0);
  EXPECT_EQ(c.surfaces, 4);
  EXPECT_EQ(c.steps, 2);
  EXPECT_EQ(c.pieces.size(), 2u);
}

TEST(SurfaceCountTest, AnEmptyLineOrOneOnTheTableCountsNothing) {
  EXPECT_EQ(CountLineSurfaces({}, {}, 0.001, 0.0).surfaces, 0);
  const Line table = MakeLine([](double) { return 0.0; }, 0.0, 0.05, 0.00005);
  EXPECT_EQ(CountLineSurfaces(table.heights, table.points, 0.001, 0.0).surfaces, 0);
}

TEST(SurfaceCountTest, TheModeIgnoresMissesAndTakesTheSmallerOnATie) {
  EXPECT_EQ(ModeOfCounts({0, 3, 3, 4, 4, 0}), 3);
  EXPECT_EQ(ModeOfCounts({2, 5, 5, 5, 2}), 5);
  EXPECT_EQ(ModeOfCounts({0, 0}), 0);
  EXPECT_EQ(EstimateSurfaceCount({3, 3, 4}, {4, 4, 5}), 3.5);
  EXPECT_EQ(EstimateSurfaceCount({}, {4, 4, 5}), 4.0);
}

TEST(SurfaceCountTest, PiecesOfOnePlaneFromCrossingLinesFormOneGroup) {
  // Two planes: z = 0.03 + 0.1 x (tilted) and z = 0.05; three lines along x and two along y on
  // each.
  std::vector<ScanPiece> pieces;
  for (int plane = 0; plane < 2; ++plane) {
    for (int k = 0; k < 5; ++k) {
      ScanPiece p;
      p.surface.type = "planar";
      for (int i = 0; i < 20; ++i) {
        const double a = 0.001 * i, b = 0.005 * (k % 3);
        const double x = plane * 0.1 + (k < 3 ? a : b), y = k < 3 ? b : a;
        const double z = plane == 0 ? 0.03 + 0.1 * (x - plane * 0.1) : 0.05;
        p.points.emplace_back(x, y, z);
      }
      pieces.push_back(p);
    }
  }
  const std::vector<PieceGroup> groups = GroupPieces(pieces);
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].pieces, 5);
  EXPECT_EQ(groups[1].pieces, 5);
  Result<PlaneFit> fit = FitPlane(groups[0].points);
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(geometry::Degrees(
                  fit->plane.AngleTo(*geometry::Plane::Create(Vec3(-0.1, 0, 1).normalized(), 0))),
              0.0, 1e-6);
  EXPECT_LT(fit->rms_m, 1e-9);
  EXPECT_FALSE(FitPlane({Vec3::Zero(), Vec3::UnitX()}).ok());
}

// A line across a ridge: its two pieces lie in the line's own vertical plane, which fits them
// exactly; they are two faces, not one. Two pieces of a line on one face (a dropout between
// them) continue one straight segment and stay together.
TEST(SurfaceCountTest, PiecesOfOneLineJoinOnlyAsAStraightContinuation) {
  const auto piece = [](int line, double x0, double x1, double z0, double slope) {
    ScanPiece p;
    p.surface.type = "planar";
    p.line = line;
    for (int i = 0; i < 20; ++i) {
      const double x = x0 + (x1 - x0) * i / 19.0;
      p.points.emplace_back(x, 0.05, z0 + slope * (x - x0));
    }
    return p;
  };
  // The ridge: up at 30 deg, then down at 30 deg, on line 0.
  const double rise = std::tan(geometry::Radians(30));
  const std::vector<ScanPiece> ridge = {piece(0, 0.00, 0.02, 0.03, rise),
                                        piece(0, 0.02, 0.04, 0.03 + 0.02 * rise, -rise)};
  EXPECT_EQ(GroupPieces(ridge).size(), 2u);
  // The same two pieces said to come from no particular line fit the vertical plane y = 0.05,
  // which no reading of a beam looking down lies on: two still.
  std::vector<ScanPiece> unsaid = ridge;
  for (ScanPiece& p : unsaid) p.line = -1;
  EXPECT_EQ(GroupPieces(unsaid).size(), 2u);
  // One face, a line with a gap in the middle (its two pieces alone cannot tell the plane), then
  // a line across: one group of three pieces on two lines.
  std::vector<ScanPiece> gap = {piece(1, 0.00, 0.015, 0.03, rise),
                                piece(1, 0.025, 0.04, 0.03 + 0.025 * rise, rise)};
  ScanPiece across;
  across.surface.type = "planar";
  across.line = 2;
  for (int i = 0; i < 20; ++i)
    across.points.emplace_back(0.02, 0.04 + 0.001 * i, 0.03 + 0.02 * rise);
  gap.push_back(across);
  const std::vector<PieceGroup> groups = GroupPieces(gap);
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0].pieces, 3);
  EXPECT_EQ(groups[0].lines(), 2);
}

// Pieces of flat readings along x at `y`, height `z`, from `x0` to `x1`, a reading a millimetre,
// said to come from `line`.
ScanPiece LevelPiece(int line, double y, double z, double x0, double x1) {
  ScanPiece p;
  p.surface.type = "planar";
  p.line = line;
  for (double x = x0; x <= x1 + 1e-9; x += 0.001) p.points.emplace_back(x, y, z);
  return p;
}

// Across a groove, two lines 6.35 mm apart: one on the top at 114 mm, the next on the floor at
// 83 mm. Two parallel straight pieces always fit a plane; this one would stand 78 deg from
// level, steeper than any face the beam looking down reads. Each stays a group of its own; a
// face sloped 40 deg across the same lines is one group.
TEST(SurfaceCountTest, PiecesOfTheTopAndOfAGroovesFloorAreNoSteepFace) {
  const std::vector<ScanPiece> groove = {LevelPiece(0, 0.158, 0.083, 0.10, 0.125),
                                         LevelPiece(1, 0.1643, 0.114, 0.07, 0.10)};
  EXPECT_EQ(GroupPieces(groove).size(), 2u);
  const double rise = 0.00635 * std::tan(geometry::Radians(40));
  const std::vector<ScanPiece> slope = {LevelPiece(0, 0.158, 0.083, 0.10, 0.125),
                                        LevelPiece(1, 0.1643, 0.083 + rise, 0.10, 0.125)};
  const std::vector<PieceGroup> one = GroupPieces(slope);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].lines(), 2);
}

// Two tops 10 mm apart in height on lines 30 mm apart fit one plane sloped 18 deg, but the lines
// between them crossed something else: pieces join only where they lie side by side, within
// 7 mm in plan of the group's. A line between them, on the same slope, joins all three.
TEST(SurfaceCountTest, PiecesApartOnTheTableAreNoOneFace) {
  const std::vector<ScanPiece> apart = {LevelPiece(0, 0.0, 0.05, 0.0, 0.03),
                                        LevelPiece(5, 0.03, 0.06, 0.0, 0.03)};
  EXPECT_EQ(GroupPieces(apart).size(), 2u);
  std::vector<ScanPiece> between = apart;
  for (int k = 1; k < 5; ++k)
    between.push_back(LevelPiece(k, 0.006 * k, 0.05 + 0.002 * k, 0, 0.03));
  const std::vector<PieceGroup> one = GroupPieces(between);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].lines(), 6);
}

}  // namespace
}  // namespace aex::knowledge_sources::range
