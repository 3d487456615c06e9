// The surface type one imprint shows, on hand-made imprints with known answers, and through
// the pad on the simulated cell.
#include "knowledge_sources/tactile/imprint_type.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "drivers/sim/scene.h"
#include "flat_imprint.h"
#include "geometry/angles.h"
#include "knowledge_sources/tactile/sources.h"
#include "support/sim_cell.h"

namespace aex::knowledge_sources::tactile {
namespace {

using geometry::Vec2;
using testing::FlatImprint;

// The pad faces down (its frame turned half a turn about x): a direction (x, y) in the table
// plane is (x, -y) in the pad's.
double AngleToDeg(const ImprintType::Line& line, double table_deg) {
  const double a = geometry::Radians(table_deg);
  const Vec2 d(std::cos(a), -std::sin(a));
  return geometry::Degrees(std::acos(std::min(1.0, std::abs(line.direction.dot(d)))));
}

TEST(ImprintTypeTest, FlatEdgeCornerAndCurvedFromOneImprint) {
  const auto all = [](const Vec2&) { return true; };
  EXPECT_EQ(ClassifyImprint(FlatImprint(Vec2::Zero(), 0.05, all, 0.02)).kind, "flat");
  EXPECT_EQ(
      ClassifyImprint(FlatImprint(Vec2::Zero(), 0.05, [](const Vec2&) { return false; })).kind,
      "none");

  // A straight edge at 30 deg across the pad, 3 mm off its centre.
  const Vec2 n(-std::sin(geometry::Radians(30)), std::cos(geometry::Radians(30)));
  const ImprintType edge = ClassifyImprint(FlatImprint(
      Vec2::Zero(), 0.05, [&](const Vec2& p) { return n.dot(p) < 0.003; }, 0.02));
  EXPECT_EQ(edge.kind, "edge") << edge.why;
  ASSERT_EQ(edge.lines.size(), 1u);
  EXPECT_LT(AngleToDeg(edge.lines[0], 30), 3.0);
  // The line lies 3 mm from the centre, within half a taxel.
  const Vec2 normal(-edge.lines[0].direction.y(), edge.lines[0].direction.x());
  EXPECT_NEAR(std::abs(normal.dot(edge.lines[0].point)), 0.003, 0.5 * testing::kPadPitch);

  // An L-shaped face: the pad with a quadrant missing (the inner corner of the L).
  const ImprintType l = ClassifyImprint(FlatImprint(
      Vec2::Zero(), 0.05, [](const Vec2& p) { return !(p.x() > 0.004 && p.y() > 0.002); }));
  EXPECT_EQ(l.kind, "corner") << l.why;
  EXPECT_NEAR(l.angle_deg, 90, 3) << l.why;

  // A face's own corner, 60 deg, under the pad.
  const Vec2 m(std::sin(geometry::Radians(60)), -std::cos(geometry::Radians(60)));
  const ImprintType wedge = ClassifyImprint(FlatImprint(
      Vec2::Zero(), 0.05,
      [&](const Vec2& p) { return p.y() > -0.004 && m.dot(p - Vec2(0.006, -0.004)) < 0; }, 0.02));
  EXPECT_EQ(wedge.kind, "corner") << wedge.why;
  EXPECT_NEAR(wedge.angle_deg, 60, 5) << wedge.why;

  // A disc 24 mm across: a flat top with a curved outline.
  const ImprintType disc = ClassifyImprint(
      FlatImprint(Vec2::Zero(), 0.05, [](const Vec2& p) { return p.norm() < 0.012; }));
  EXPECT_EQ(disc.kind, "curved") << disc.why;
  EXPECT_TRUE(disc.flat_readings);

  // A cylinder lying under the pad: the press on a line, the readings falling away from it.
  drivers::TactileImprint cylinder = FlatImprint(Vec2::Zero(), 0.05, all);
  for (int r = 0; r < cylinder.rows; ++r) {
    for (int c = 0; c < cylinder.cols; ++c) {
      const double d = std::abs(c - 7.5) * testing::kPadPitch;  // from its axis along the rows
      cylinder.pressure[r * cylinder.cols + c] =
          static_cast<float>(std::max(0.0, 1 - d * d / (0.008 * 0.008)));
    }
  }
  const ImprintType curved = ClassifyImprint(cylinder);
  EXPECT_EQ(curved.kind, "curved") << curved.why;
  EXPECT_FALSE(curved.flat_readings);
}

// A block and a peg 20 mm across, side by side, as the laser would have left them.
std::string BlockAndPeg() {
  nlohmann::json polygon = nlohmann::json::array();
  for (int k = 0; k < 24; ++k)
    polygon.push_back({0.01 * std::cos(k * M_PI / 12), 0.01 * std::sin(k * M_PI / 12)});
  return nlohmann::json{{"format", "aex-scene/1"},
                        {"name", "block-and-peg"},
                        {"workspace", {{"min", {0, 0, 0}}, {"max", {0.305, 0.305, 0.2}}}},
                        {"objects",
                         {{{"id", "block"},
                           {"shape", {{"type", "box"}, {"size", {0.06, 0.05, 0.03}}}},
                           {"pose", {{"position", {0.09, 0.1, 0}}, {"rpy_deg", {0, 0, 20}}}}},
                          {{"id", "peg"},
                           {"shape", {{"type", "prism"}, {"polygon", polygon}, {"height", 0.04}}},
                           {"pose", {{"position", {0.2, 0.2, 0}}, {"rpy_deg", {0, 0, 0}}}}}}}}
      .dump();
}

TEST(ImprintTypeTest, ThePadTellsABlocksTopFromAPegsThroughTheCell) {
  testing::SourceList ks(AddTactileSources);
  testing::SimCell cell(BlockAndPeg(), "block-and-peg");
  for (int i = 0; i < 2; ++i) {
    const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell.scene.objects[i]);
    const geometry::Box3 b = truth.polyhedron.Bounds();
    const blackboard::EntityId o = cell.PostObject(
        truth.id, geometry::Vec3(truth.centroid.x(), truth.centroid.y(), b.max().z()), b);
    const testing::SimCell::Outcome r = cell.RunOn(ks["tactile.surface_type"], o);
    ASSERT_FALSE(r.failed) << r.reason;
    const std::string type =
        std::get<std::string>(cell.snapshot()->Current(o, "object.surface_type")->value);
    // The block's top covers the pad; the peg's shows its round edge inside it.
    EXPECT_EQ(type, i == 0 ? "planar" : "planar and curved") << truth.id;
  }
}

}  // namespace
}  // namespace aex::knowledge_sources::tactile
