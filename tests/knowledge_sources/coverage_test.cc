#include "knowledge_sources/integration/coverage.h"

#include <gtest/gtest.h>

#include "modeler/halfspace_modeler.h"

namespace aex::knowledge_sources::integration {
namespace {

using geometry::Plane;
using geometry::Vec3;

// A block 60 x 40 x 50 mm (x, y, z) standing on the table; its side facing -y is plane 2.
geometry::Polyhedron Block() {
  const std::vector<Plane> planes = {
      *Plane::Create(Vec3::UnitX(), 0.06), *Plane::Create(-Vec3::UnitX(), 0),
      *Plane::Create(-Vec3::UnitY(), 0),   *Plane::Create(Vec3::UnitY(), 0.04),
      *Plane::Create(Vec3::UnitZ(), 0.05), *Plane::Create(-Vec3::UnitZ(), 0)};
  modeler::Model m = modeler::BuildByClipping(modeler::ExactPlanes(planes));
  EXPECT_TRUE(m.ok()) << m.message;
  return m.polyhedron;
}

// Points on the -y side (y = 0) over x in [x0, x1], z in [z0, z1], every 2 mm.
std::vector<Vec3> SidePoints(double x0, double x1, double z0, double z1) {
  std::vector<Vec3> out;
  for (double x = x0; x <= x1 + 1e-9; x += 0.002) {
    for (double z = z0; z <= z1 + 1e-9; z += 0.002) out.emplace_back(x, 0, z);
  }
  return out;
}

// A side measured from 20 mm up to its top (a patch half-way up, a view of its upper part):
// the part below, 60 x 20 mm less the margin, is what no measurement came near.
TEST(CoverageTest, TheLowerPartOfASideMeasuredFromHalfWayUpIsUnseen) {
  const geometry::Polyhedron block = Block();
  const std::vector<std::vector<Vec3>> measured = {SidePoints(0.002, 0.058, 0.03, 0.048),
                                                   SidePoints(0.002, 0.058, 0.02, 0.04)};
  const std::optional<UnseenPart> part = LargestUnseenPart(block, 2, measured);
  ASSERT_TRUE(part.has_value());
  EXPECT_NEAR(part->face_m2, 0.06 * 0.05, 1e-9);
  // Below z = 20 mm less the 3 mm margin: 17 mm; the 2 mm grid rounds it to 16 or 18.
  EXPECT_NEAR(part->area_m2, 0.06 * 0.017, 0.06 * 0.002);
  EXPECT_NEAR(part->centre.z(), 0.0085, 0.0015);
  EXPECT_NEAR(part->centre.x(), 0.03, 0.0015);
  for (const Vec3& c : part->corners) {
    EXPECT_NEAR(c.y(), 0, 1e-9);  // on the face's plane
    EXPECT_LT(c.z(), 0.0185);
  }
}

// Measurements over the whole side, 6 mm apart as the coarse scan lines are, leave only strips
// between them and along the edges, too narrow to be a part; with no measurement on it, the
// whole face is the part.
TEST(CoverageTest, StripsBetweenMeasurementsAreNoPartAndAnUnmeasuredFaceIsOneWhole) {
  const geometry::Polyhedron block = Block();
  std::vector<std::vector<Vec3>> lines;
  for (double z = 0.002; z < 0.05; z += 0.006) lines.push_back(SidePoints(0.002, 0.058, z, z));
  EXPECT_FALSE(LargestUnseenPart(block, 2, lines).has_value());
  // Lines 10 mm apart leave strips 4 mm wide and over 200 mm2 each between them: too narrow.
  lines.clear();
  for (double z = 0.002; z < 0.05; z += 0.010) lines.push_back(SidePoints(0.002, 0.058, z, z));
  EXPECT_FALSE(LargestUnseenPart(block, 2, lines).has_value());
  const std::optional<UnseenPart> whole = LargestUnseenPart(block, 2, {});
  ASSERT_TRUE(whole.has_value());
  EXPECT_NEAR(whole->area_m2, 0.06 * 0.05, 1e-6);
  // A plane the polyhedron has no face on, and one out of range, have no part.
  EXPECT_FALSE(LargestUnseenPart(block, 17, {}).has_value());
  EXPECT_FALSE(LargestUnseenPart(block, -1, {}).has_value());
}

// A side measured all over but for a corner 10 x 13 mm at the table and a strip 2-4 mm high along
// the table (where an undercut cuts the model's corner off, and the readings end above the
// table): the part joins the strip to the corner, 220 mm2 spread along 61 mm, but the corner is
// as wide as a part must be, so the part is what no measurement came near.
TEST(CoverageTest, AWideCornerJoinedToAStripAlongTheTableIsAPart) {
  const geometry::Polyhedron block = Block();
  const std::vector<std::vector<Vec3>> measured = {SidePoints(0.002, 0.058, 0.016, 0.048),
                                                   SidePoints(0.002, 0.047, 0.005, 0.016)};
  const std::optional<UnseenPart> part = LargestUnseenPart(block, 2, measured);
  ASSERT_TRUE(part.has_value());
  EXPECT_NEAR(part->area_m2, 264e-6, 30e-6);
  double right = 0, top = 0;
  for (const Vec3& c : part->corners) right = std::max(right, c.x()), top = std::max(top, c.z());
  EXPECT_NEAR(right, 0.06, 1e-9);  // the part reaches the corner
  EXPECT_NEAR(top, 0.012, 0.0021);
}

}  // namespace
}  // namespace aex::knowledge_sources::integration
