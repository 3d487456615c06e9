#include "knowledge_sources/tactile/edges.h"

#include <gtest/gtest.h>

#include <cmath>

#include "flat_imprint.h"
#include "geometry/angles.h"

namespace aex::knowledge_sources::tactile {
namespace {

using geometry::Vec2;
using geometry::Vec3;

// The pad flat on the table plane z = 0.03; a taxel reads 1 where `on` says the face is under it.
template <typename On>
drivers::TactileImprint Imprint(const Vec2& centre, On on) {
  return aex::testing::FlatImprint(centre, 0.03, on);
}

FaceFrame Face() {
  return FaceFrame::Of(*geometry::Plane::Create(Vec3::UnitZ(), 0.03), Vec3::Zero());
}

TEST(EdgesTest, AStraightEdgeUnderThePadIsFoundWhereItIs) {
  // The face ends along a line 10 deg off the pad's columns, 6 mm to the right of the pad's centre.
  const double a = geometry::Radians(10);
  const Vec2 n(std::cos(a), std::sin(a));
  const auto on = [&](const Vec2& p) { return p.dot(n) < 0.026; };
  const std::optional<EdgeLine> e = EdgeInImprint(Imprint(Vec2(0.02, 0), on), Face());
  ASSERT_TRUE(e.has_value());
  EXPECT_LT(geometry::Degrees(std::acos(std::clamp(e->normal.dot(n), -1.0, 1.0))), 4.0);
  EXPECT_NEAR(e->offset, 0.026, 0.0013);  // half a taxel
  // Nothing ends under the pad: no edge; and a taxel that read only a little is no edge either.
  EXPECT_FALSE(
      EdgeInImprint(Imprint(Vec2(0, 0), [](const Vec2&) { return true; }), Face()).has_value());
  drivers::TactileImprint faint = Imprint(Vec2(0.02, 0), on);
  for (float& v : faint.pressure) v = v > 0.5f ? 1.0f : 0.5f;
  EXPECT_FALSE(EdgeInImprint(faint, Face()).has_value());
}

TEST(EdgesTest, ACornerUnderThePadGivesItsLongerEdge) {
  // The face is x < -0.008 and y > -0.008: under a pad centred at the origin (40 x 25 mm) the
  // edge along y runs 19 mm, the one along x 11 mm.
  const auto on = [](const Vec2& p) { return p.x() < -0.008 && p.y() > -0.008; };
  const std::optional<EdgeLine> e = EdgeInImprint(Imprint(Vec2(0, 0), on), Face());
  ASSERT_TRUE(e.has_value());
  EXPECT_GT(e->normal.x(), std::cos(geometry::Radians(5)))
      << e->normal.transpose();  // out of the face: +x
  EXPECT_NEAR(e->offset, -0.008, 0.0013);
}

TEST(EdgesTest, TheSidesOfASquareMeetAtItsCornersAndACornerFitIsOutvoted) {
  // A 40 mm square about the origin, each side seen twice, and one line fitted across a corner.
  std::vector<EdgeLine> lines;
  for (int k = 0; k < 4; ++k) {
    const Vec2 n(std::cos(k * M_PI / 2), std::sin(k * M_PI / 2));
    for (double wobble : {-0.02, 0.02}) {
      lines.push_back({Vec2(n + wobble * Vec2(-n.y(), n.x())).normalized(), 0.02, 10, 0.0005});
    }
  }
  lines.push_back(
      {Vec2(std::cos(0.35), std::sin(0.35)), 0.021, 6, 0.0012});  // 20 deg off, worse fit
  const FacePolygon p = PolygonOf(lines);
  ASSERT_EQ(p.edges.size(), 4u);
  for (const auto& v : p.vertices) {
    ASSERT_TRUE(v.has_value());
    EXPECT_NEAR(std::abs(v->x()), 0.02, 0.001);
    EXPECT_NEAR(std::abs(v->y()), 0.02, 0.001);
  }
  // Two parallel sides alone do not meet.
  const FacePolygon two = PolygonOf({lines[0], lines[4]});
  for (const auto& v : two.vertices) EXPECT_FALSE(v.has_value());
}

}  // namespace
}  // namespace aex::knowledge_sources::tactile
