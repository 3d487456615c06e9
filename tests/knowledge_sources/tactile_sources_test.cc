// The tactile knowledge sources on the simulated cell, through the blackboard, against the
// scenes' ground truth.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "drivers/sim/scene.h"
#include "geometry/angles.h"
#include "geometry/polygon.h"
#include "knowledge_sources/integration/source.h"
#include "knowledge_sources/range/sources.h"
#include "knowledge_sources/tactile/sources.h"
#include "support/sim_cell.h"

namespace aex::knowledge_sources::tactile {
namespace {

using namespace aex::blackboard;
using aex::testing::SimCell;
using geometry::Box3;
using geometry::Vec2;
using geometry::Vec3;

struct Sources : aex::testing::SourceList {
  Sources() : SourceList(AddTactileSources) {}
};

// A thin object as the laser would have left it: position and a 3-D box of its true extent.
EntityId PostThinObject(SimCell& cell, int i) {
  const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell.scene.objects[i]);
  const Box3 b = truth.polyhedron.Bounds();
  return cell.PostObject(truth.id, Vec3(truth.centroid.x(), truth.centroid.y(), b.max().z()), b);
}

// The true footprint's length and width (the smallest rectangle around its top vertices).
std::pair<double, double> TrueLengthWidth(const drivers::sim::TruthObject& t) {
  std::vector<Vec2> top;
  for (const Vec3& v : t.polyhedron.vertices) {
    if (v.z() > t.polyhedron.Bounds().max().z() - 1e-9) top.push_back(v.head<2>());
  }
  const geometry::Extent e = geometry::MinAreaExtent(top);
  return {e.length, e.width};
}

TEST(CompositeImprintTest, TheKeyAndTheWrenchOfScene4) {
  auto cell = SimCell::FromSceneFile("experiment-4.json");
  Sources ks;
  for (int i = 0; i < 2; ++i) {
    const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell->scene.objects[i]);
    const EntityId o = PostThinObject(*cell, i);
    std::vector<EntityId> targets = ks["tactile.composite_imprint"].Targets(*cell->snapshot());
    ASSERT_EQ(std::count(targets.begin(), targets.end(), o), 1) << truth.id;
    const SimCell::Outcome r = cell->RunOn(ks["tactile.composite_imprint"], o);
    ASSERT_FALSE(r.failed) << r.reason;
    const nlohmann::json j = nlohmann::json::parse(
        std::get<JsonText>(cell->snapshot()->Current(o, "object.imprint")->value).text);
    EXPECT_TRUE(j["complete"].get<bool>()) << truth.id;
    const double footprint = truth.volume_m3 / truth.polyhedron.Bounds().Size().z();
    const auto [length, width] = TrueLengthWidth(truth);
    // At the pad's 2.54 mm pitch: the area within 5 %, length and width within a pitch.
    EXPECT_NEAR(j["area_m2"].get<double>(), footprint, 0.05 * footprint) << truth.id;
    EXPECT_NEAR(j["length_m"].get<double>(), length, 0.00254) << truth.id;
    EXPECT_NEAR(j["width_m"].get<double>(), width, 0.00254) << truth.id;
    std::vector<Vec2> outline;
    for (const auto& v : j["outline"]) outline.emplace_back(v[0].get<double>(), v[1].get<double>());
    const geometry::Polygon2 polygon(outline);
    EXPECT_TRUE(polygon.IsSimple()) << truth.id;
    EXPECT_NEAR(polygon.Area(), footprint, 0.05 * footprint) << truth.id;
    std::printf("%s: outline of %zu corners, area %.0f mm2\n", truth.id.c_str(), outline.size(),
                polygon.Area() * 1e6);
    EXPECT_FALSE(j["image_png_base64"].get<std::string>().empty());
    std::printf(
        "%s: %d presses, area %.0f mm2 (true %.0f), length %.1f mm (%.1f), width %.1f mm (%.1f), "
        "%.0f s\n",
        truth.id.c_str(), j["presses"].get<int>(), j["area_m2"].get<double>() * 1e6,
        footprint * 1e6, j["length_m"].get<double>() * 1000, length * 1000,
        j["width_m"].get<double>() * 1000, width * 1000, r.robot_time_s);
    targets = ks["tactile.composite_imprint"].Targets(*cell->snapshot());
    EXPECT_EQ(std::count(targets.begin(), targets.end(), o), 0);
  }
}

// Thin objects of other outlines, 3 mm thick: a T, an L, a disc, and a block in the cell. (An L
// 10 mm from a 30 mm block: tests/knowledge_sources/vision_sources_test.cc, its box no longer
// joined to the block's by the block's shadow.)
std::string ThinShapes() {
  nlohmann::json disc = nlohmann::json::array();
  for (int k = 0; k < 32; ++k)
    disc.push_back({0.018 * std::cos(k * M_PI / 16), 0.018 * std::sin(k * M_PI / 16)});
  const auto prism = [](const std::string& id, const nlohmann::json& polygon, double x, double y,
                        double yaw) {
    return nlohmann::json{{"id", id},
                          {"shape", {{"type", "prism"}, {"polygon", polygon}, {"height", 0.003}}},
                          {"pose", {{"position", {x, y, 0}}, {"rpy_deg", {0, 0, yaw}}}}};
  };
  nlohmann::json tee = {{-0.006, -0.03}, {0.006, -0.03}, {0.006, 0.01}, {0.03, 0.01},
                        {0.03, 0.022},   {-0.03, 0.022}, {-0.03, 0.01}, {-0.006, 0.01}};
  nlohmann::json ell = {{0, 0},         {0.05, 0},      {0.05, 0.014},
                        {0.014, 0.014}, {0.014, 0.045}, {0, 0.045}};
  return nlohmann::json{{"format", "aex-scene/1"},
                        {"name", "thin-shapes"},
                        {"workspace", {{"min", {0, 0, 0}}, {"max", {0.305, 0.305, 0.2}}}},
                        {"objects",
                         {prism("tee", tee, 0.08, 0.22, 15),
                          prism("ell", ell, 0.17, 0.05, -10),
                          prism("disc", disc, 0.08, 0.08, 0),
                          {{"id", "block"},
                           {"shape", {{"type", "box"}, {"size", {0.03, 0.04, 0.03}}}},
                           {"pose", {{"position", {0.27, 0.22, 0}}, {"rpy_deg", {0, 0, -10}}}}}}}}
      .dump();
}

TEST(CompositeImprintTest, ATeeAnEllAndADiscWithinFivePerCentAndAPitch) {
  SimCell cell(ThinShapes(), "thin-shapes");
  Sources ks;
  for (int i = 0; i < 3; ++i) {
    const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell.scene.objects[i]);
    const EntityId o = PostThinObject(cell, i);
    const SimCell::Outcome r = cell.RunOn(ks["tactile.composite_imprint"], o);
    ASSERT_FALSE(r.failed) << truth.id << ": " << r.reason;
    const nlohmann::json j = nlohmann::json::parse(
        std::get<JsonText>(cell.snapshot()->Current(o, "object.imprint")->value).text);
    const double footprint = truth.volume_m3 / truth.polyhedron.Bounds().Size().z();
    const auto [length, width] = TrueLengthWidth(truth);
    std::printf("%s: area %.0f mm2 (true %.0f), length %.1f mm (%.1f), width %.1f mm (%.1f)\n",
                truth.id.c_str(), j["area_m2"].get<double>() * 1e6, footprint * 1e6,
                j["length_m"].get<double>() * 1000, length * 1000,
                j["width_m"].get<double>() * 1000, width * 1000);
    EXPECT_TRUE(j["complete"].get<bool>()) << truth.id;
    EXPECT_NEAR(j["area_m2"].get<double>(), footprint, 0.05 * footprint) << truth.id;
    EXPECT_NEAR(j["length_m"].get<double>(), length, 0.00254) << truth.id;
    EXPECT_NEAR(j["width_m"].get<double>(), width, 0.00254) << truth.id;
    // The outline is the contact's boundary, not its hull (an L's hull is half as large again):
    // a simple polygon, its area within 5 %, every corner of it within a pitch of the true
    // outline.
    const nlohmann::json object = nlohmann::json::parse(ThinShapes())["objects"][i];
    const double yaw = geometry::Radians(object["pose"]["rpy_deg"][2].get<double>());
    const Vec2 at(object["pose"]["position"][0].get<double>(),
                  object["pose"]["position"][1].get<double>());
    std::vector<Vec2> true_outline;
    for (const auto& v : object["shape"]["polygon"]) {
      const Vec2 p(v[0].get<double>(), v[1].get<double>());
      true_outline.push_back(at + Eigen::Rotation2Dd(yaw) * p);
    }
    std::vector<Vec2> outline;
    for (const auto& v : j["outline"]) outline.emplace_back(v[0].get<double>(), v[1].get<double>());
    const geometry::Polygon2 polygon(outline);
    EXPECT_TRUE(polygon.IsSimple()) << truth.id;
    EXPECT_NEAR(polygon.Area(), footprint, 0.05 * footprint) << truth.id;
    const auto nearest_edge = [](const Vec2& p, const std::vector<Vec2>& loop) {
      double best = 1e9;
      for (size_t k = 0; k < loop.size(); ++k)
        best = std::min(best, geometry::SegmentDistance(p, loop[k], loop[(k + 1) % loop.size()]));
      return best;
    };
    double worst = 0;
    for (const Vec2& v : outline) worst = std::max(worst, nearest_edge(v, true_outline));
    std::printf("%s: outline of %zu corners (true %zu), the farthest %.1f mm off, area %.0f mm2\n",
                truth.id.c_str(), outline.size(), true_outline.size(), 1000 * worst,
                polygon.Area() * 1e6);
    EXPECT_LT(worst, 0.00254) << truth.id;
    // The T's eight corners and the L's six, each within two pitches of the true one (the pad
    // rounds a corner off).
    if (truth.id != "disc") {
      EXPECT_EQ(outline.size(), true_outline.size()) << truth.id;
      for (const Vec2& corner : true_outline) {
        double best = 1e9;
        for (const Vec2& v : outline) best = std::min(best, (v - corner).norm());
        EXPECT_LT(best, 2 * 0.00254) << truth.id;
      }
    }
  }
}

TEST(CompositeImprintTest, BadCasesAreFailedOutcomesWithAReason) {
  auto cell = SimCell::FromSceneFile("experiment-4.json");
  Sources ks;
  const EntityId key = PostThinObject(*cell, 1);
  Devices none = cell->devices;
  none.tactile = nullptr;
  ActionId a = *cell->bb->BeginAction({cell->session, "tactile.composite_imprint", "tactile", key});
  ActionBatch batch;
  ks["tactile.composite_imprint"].Run(key, *cell->snapshot(), none, &batch);
  EXPECT_EQ(batch.reason(), "sensor failed: no tactile pad in this cell");
  EXPECT_TRUE(batch.posts().empty());
  ASSERT_TRUE(cell->bb->Commit(a, std::move(batch)).ok());
  // A thin object where there is none.
  ActionId b = *cell->bb->BeginAction({cell->session, "operator.objects", "none", cell->workspace});
  ActionBatch post;
  EntityRef ghost = post.NewEntity(EntityKind::kObject, cell->workspace, "ghost");
  post.PostDescriptor(ghost, "object.position", Vec3(0.26, 0.06, 0.003));
  post.PostDescriptor(ghost, "object.bbox", Box3(Vec3(0.25, 0.05, 0), Vec3(0.27, 0.07, 0.003)));
  const EntityId g = cell->bb->Commit(b, std::move(post))->entities[0];
  const SimCell::Outcome r = cell->RunOn(ks["tactile.composite_imprint"], g);
  EXPECT_TRUE(r.failed);
  EXPECT_EQ(r.reason, "no contact: the pad found nothing at the object's position");
  EXPECT_EQ(r.descriptors, 0u);
}

TEST(TactileComplianceTest, ThePadsGiveTellsTheFoamsOfScene5AndARigidBlock) {
  Sources ks;
  auto cell = SimCell::FromSceneFile("experiment-5.json");
  for (int i = 0; i < 2; ++i) {
    const EntityId o = PostThinObject(*cell, i);  // position and true box
    const SimCell::Outcome r = cell->RunOn(ks["tactile.compliance"], o);
    ASSERT_FALSE(r.failed) << r.reason;
    const double k = std::get<double>(cell->snapshot()->Current(o, "object.compliance")->value);
    const double truth = cell->scene.objects[i].stiffness_n_per_m;
    std::printf("%s: stiffness by the pad %.0f N/m (true %.0f)\n",
                cell->scene.objects[i].id.c_str(), k, truth);
    EXPECT_NEAR(k, truth, 0.1 * truth) << cell->scene.objects[i].id;
    EXPECT_TRUE(ks["tactile.compliance"].Targets(*cell->snapshot()).empty());  // measured
  }
  // Experiment 1's block has a slanted top: pressed level, the pad meets it on a corner's few
  // taxels, which the press takes to their full scale before it is firm enough to tell; pressed
  // along the top's normal (the laser's surface, posted here from the truth), flat, and the
  // bound is far above the integration's 20,000 N/m compliant limit: the block gave nothing.
  auto rigid = SimCell::FromSceneFile("experiment-1.json");
  const EntityId block = PostThinObject(*rigid, 0);
  SimCell::Outcome r = rigid->RunOn(ks["tactile.compliance"], block);
  EXPECT_TRUE(r.failed);
  EXPECT_NE(r.reason.find("full scale"), std::string::npos) << r.reason;
  EXPECT_EQ(r.descriptors, 0u);
  {
    const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(rigid->scene.objects[0]);
    const ActionId a = *rigid->bb->BeginAction({rigid->session, "test", "range", block});
    ActionBatch batch;
    EntityRef top = batch.NewEntity(EntityKind::kSurface, block, "top");
    for (const geometry::Plane& q : truth.polyhedron.planes)
      if (q.normal().z() > 0.9) batch.PostDescriptor(top, "surface.plane", q);
    ASSERT_TRUE(rigid->bb->Commit(a, std::move(batch)).ok());
  }
  r = rigid->RunOn(ks["tactile.compliance"], block);
  ASSERT_FALSE(r.failed) << r.reason;
  EXPECT_GT(std::get<double>(rigid->snapshot()->Current(block, "object.compliance")->value), 5e4);
  // Over nothing (the box where no object is) the pad says so and posts nothing.
  const EntityId nothing = rigid->PostObject("ghost", Vec3(0.02, 0.28, 0.03),
                                             Box3(Vec3(0.0, 0.26, 0), Vec3(0.04, 0.30, 0.03)));
  const SimCell::Outcome none = rigid->RunOn(ks["tactile.compliance"], nothing);
  EXPECT_TRUE(none.failed);
  EXPECT_EQ(none.descriptors, 0u);
  EXPECT_NE(none.reason.find("no contact"), std::string::npos) << none.reason;
}

TEST(TraceEdgesTest, TheTopsOfScene6sBlocksHaveFourEdgesAndTheirCorners) {
  auto cell = SimCell::FromSceneFile("experiment-6.json");
  Sources ks;
  aex::testing::SourceList range(range::AddRangeSources);
  for (int i : {0, 1}) {
    const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell->scene.objects[i]);
    const EntityId o = PostThinObject(*cell, i);  // position and the true 3-D box
    ASSERT_FALSE(cell->RunOn(range["range.surface_count"], o).failed);
    for (EntityId s : range["range.surface_normal"].Targets(*cell->snapshot())) {
      ASSERT_FALSE(cell->RunOn(range["range.surface_normal"], s).failed);
    }
    const std::vector<EntityId> tops = ks["tactile.trace_edges"].Targets(*cell->snapshot());
    ASSERT_EQ(tops.size(), 1u) << truth.id;
    const SimCell::Outcome r = cell->RunOn(ks["tactile.trace_edges"], tops[0]);
    ASSERT_FALSE(r.failed) << r.reason;
    Snapshot s = cell->snapshot();
    const std::vector<EntityId> edges = s->Children(tops[0], EntityKind::kEdge);
    const std::vector<EntityId> vertices = s->Children(tops[0], EntityKind::kVertex);
    EXPECT_EQ(edges.size(), 4u) << truth.id;
    ASSERT_EQ(vertices.size(), 4u) << truth.id;
    // Each corner within 3 mm of a true top vertex (the pad's pitch is 2.54 mm).
    const double top_z = truth.polyhedron.Bounds().max().z();
    double worst = 0;
    for (EntityId v : vertices) {
      const Vec3 x = std::get<Vec3>(s->Current(v, "vertex.location")->value);
      double best = 1e9;
      for (const Vec3& y : truth.polyhedron.vertices) {
        if (y.z() > top_z - 1e-6) best = std::min(best, (x - y).norm());
      }
      worst = std::max(worst, best);
      EXPECT_EQ(s->Current(v, "vertex.location")->status, DescriptorStatus::kVerified);
    }
    EXPECT_LT(worst, 0.003) << truth.id;
    for (EntityId e : edges) {
      const double length = std::get<double>(s->Current(e, "edge.length")->value);
      const double a = cell->scene.objects[i].shape.size.x(),
                   b = cell->scene.objects[i].shape.size.y();
      EXPECT_LT(std::min(std::abs(length - a), std::abs(length - b)), 0.004)
          << truth.id << ": " << length;
    }
    std::printf("%s: 4 edges traced, corners within %.2f mm, %.0f s\n", truth.id.c_str(),
                worst * 1000, r.robot_time_s);
  }
}

// The true face of `truth` whose normal is nearest `n`, and the angle to it.
double DegreesToNearestFace(const drivers::sim::TruthObject& truth, const Vec3& n) {
  double best = 180;
  for (const geometry::Plane& p : truth.polyhedron.planes)
    best = std::min(best, geometry::Degrees(std::acos(std::clamp(p.normal().dot(n), -1.0, 1.0))));
  return best;
}

// Scene 6's block_a with its top measured by the laser (and its sides, when `sides`), then
// traced by the pad: `object` and its `top`.
class AdjacentSurfacesTest : public ::testing::Test {
 protected:
  void Trace(bool sides) {
    object = PostThinObject(*cell, 0);
    ASSERT_FALSE(cell->RunOn(range["range.surface_count"], object).failed);
    for (EntityId s : range["range.surface_normal"].Targets(*cell->snapshot()))
      ASSERT_FALSE(cell->RunOn(range["range.surface_normal"], s).failed);
    if (sides) {
      ASSERT_FALSE(cell->RunOn(range["range.side_surfaces"], object).failed);
    }
    const std::vector<EntityId> tops = ks["tactile.trace_edges"].Targets(*cell->snapshot());
    ASSERT_EQ(tops.size(), 1u);
    top = tops[0];
    ASSERT_FALSE(cell->RunOn(ks["tactile.trace_edges"], top).failed);
  }

  std::unique_ptr<SimCell> cell = SimCell::FromSceneFile("experiment-6.json");
  Sources ks;
  aex::testing::SourceList range{range::AddRangeSources};
  EntityId object = 0, top = 0;
};

TEST_F(AdjacentSurfacesTest,
       EachTracedEdgeHasItsNeighbourKnownOrHypothesizedAndTheLaserMeasuresIt) {
  // Scene 6's block_a with only its top measured: no side is known when the pad traces the
  // top, so each of the four edges gets a neighbour hypothesized orthogonal to the top; the
  // laser then finds each side there, within a degree of the truth.
  const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell->scene.objects[0]);
  ASSERT_NO_FATAL_FAILURE(Trace(false));
  Snapshot s = cell->snapshot();
  std::vector<EntityId> hypothesized;
  for (EntityId e : s->Children(top, EntityKind::kEdge)) {
    const Descriptor* h = s->Current(e, "edge.adjacent_plane");
    ASSERT_NE(h, nullptr) << "edge " << e;
    EXPECT_EQ(h->status, DescriptorStatus::kHypothesized);
    // A box's side is orthogonal to its top: the hypothesis is right to the tracing's accuracy.
    EXPECT_LT(DegreesToNearestFace(truth, std::get<geometry::Plane>(h->value).normal()), 2.0);
    hypothesized.push_back(e);
  }
  ASSERT_EQ(hypothesized.size(), 4u);
  EXPECT_EQ(range["range.verify_adjacent"].Targets(*s).size(), 4u);
  for (EntityId e : hypothesized) {
    const SimCell::Outcome r = cell->RunOn(range["range.verify_adjacent"], e);
    ASSERT_FALSE(r.failed) << r.reason;
  }
  s = cell->snapshot();
  int sides = 0;
  for (EntityId surface : s->Children(object, EntityKind::kSurface)) {
    const Descriptor* p = s->Current(surface, "surface.plane");
    const Descriptor* adjacent = s->Current(surface, "surface.adjacent");
    if (p == nullptr || adjacent == nullptr) continue;
    ++sides;
    EXPECT_EQ(p->status, DescriptorStatus::kVerified);
    EXPECT_EQ(std::get<std::vector<EntityId>>(adjacent->value), std::vector<EntityId>{top});
    EXPECT_LT(DegreesToNearestFace(truth, std::get<geometry::Plane>(p->value).normal()), 1.0);
  }
  EXPECT_EQ(sides, 4);
  for (EntityId e : hypothesized)
    EXPECT_EQ(s->Current(e, "edge.adjacent_plane")->status, DescriptorStatus::kVerified);
  EXPECT_TRUE(range["range.verify_adjacent"].Targets(*s).empty());
}

TEST_F(AdjacentSurfacesTest, APatchOutsideTheObjectsBoxIsAnotherObjectsAndRejectsTheHypothesis) {
  // The block's box as a coarse look might have left it, 10 mm short of each side: the laser's
  // patch on the side lies outside it, as a neighbour's face would, and is not taken for the
  // block's.
  ASSERT_NO_FATAL_FAILURE(Trace(false));
  Snapshot s = cell->snapshot();
  const Box3 box = std::get<Box3>(s->Current(object, "object.bbox")->value);
  ActionBatch shrink;
  shrink.PostDescriptor(object, "object.bbox",
                        Box3(box.min() + Vec3(0.01, 0.01, 0), box.max() - Vec3(0.01, 0.01, 0)),
                        PostOptions::Superseding(s->Current(object, "object.bbox")->id));
  const ActionId a = *cell->bb->BeginAction({cell->session, "test.box", "none", object});
  ASSERT_TRUE(cell->bb->Commit(a, std::move(shrink)).ok());
  const EntityId e = s->Children(top, EntityKind::kEdge).front();
  const size_t before = s->Children(object, EntityKind::kSurface).size();
  const SimCell::Outcome r = cell->RunOn(range["range.verify_adjacent"], e);
  ASSERT_FALSE(r.failed) << r.reason;
  s = cell->snapshot();
  const Descriptor* last = s->History(e, "edge.adjacent_plane").back();
  EXPECT_EQ(last->status, DescriptorStatus::kRejected);
  EXPECT_EQ(s->Children(object, EntityKind::kSurface).size(), before);
}

TEST_F(AdjacentSurfacesTest, AHypothesisThatAMeasuredSideExplainsIsRetiredWithoutAMeasurement) {
  // The top traced before the sides were known, then the laser's side surfaces: the
  // integration finds each hypothesized neighbour held by a measured side and retires it, so
  // the laser has nothing left to verify across the edges.
  ASSERT_NO_FATAL_FAILURE(Trace(false));
  ASSERT_EQ(range["range.verify_adjacent"].Targets(*cell->snapshot()).size(), 4u);
  ASSERT_FALSE(cell->RunOn(range["range.side_surfaces"], object).failed);
  std::unique_ptr<KnowledgeSource> fuse = integration::MakeIntegrationSource();
  ASSERT_FALSE(cell->RunOn(*fuse, object).failed);
  Snapshot s = cell->snapshot();
  EXPECT_TRUE(range["range.verify_adjacent"].Targets(*s).empty());
  for (EntityId e : s->Children(top, EntityKind::kEdge)) {
    const Descriptor* last = s->History(e, "edge.adjacent_plane").back();
    EXPECT_EQ(last->status, DescriptorStatus::kSuperseded);
  }
}

TEST_F(AdjacentSurfacesTest, AKnownNeighbourIsListedAndAPlaneThatDoesNotHoldTheEdgeIsRejected) {
  // The same top traced once its sides are known (the laser's side surfaces): the neighbours
  // are listed in surface.adjacent, and nothing is hypothesized.
  ASSERT_NO_FATAL_FAILURE(Trace(true));
  const std::vector<EntityId> tops = {top};
  Snapshot s = cell->snapshot();
  const Descriptor* adjacent = s->Current(tops[0], "surface.adjacent");
  ASSERT_NE(adjacent, nullptr);
  EXPECT_EQ(std::get<std::vector<EntityId>>(adjacent->value).size(), 4u);
  for (EntityId e : s->Children(tops[0], EntityKind::kEdge))
    EXPECT_EQ(s->Current(e, "edge.adjacent_plane"), nullptr);
  // An edge traced 15 mm out in the air beyond the real one (as a wrong tracing would put it),
  // its neighbour hypothesized: the laser finds the real side 15 mm from that edge, so it does
  // not hold it; the hypothesis is rejected and no surface is added.
  const EntityId real = s->Children(tops[0], EntityKind::kEdge).front();
  const auto& seg = std::get<geometry::Segment3>(s->Current(real, "edge.pose")->value);
  const Vec3 top_n =
      std::get<geometry::Plane>(s->Current(tops[0], "surface.plane")->value).normal();
  Vec3 out = (seg.b - seg.a).normalized().cross(top_n);
  const Vec3 centre = std::get<Vec3>(s->Current(object, "object.position")->value);
  if (out.dot(0.5 * (seg.a + seg.b) - centre) < 0) out = -out;
  ActionBatch wrong;
  EntityRef e = wrong.NewEntity(EntityKind::kEdge, tops[0], "e-wrong");
  wrong.PostDescriptor(e, "edge.pose", geometry::Segment3{seg.a + 0.015 * out, seg.b + 0.015 * out},
                       PostOptions::WithStatus(DescriptorStatus::kVerified));
  wrong.PostDescriptor(e, "edge.adjacent_plane",
                       *geometry::Plane::Create(out, out.dot(seg.a) + 0.015));
  const size_t before = s->Children(object, EntityKind::kSurface).size();
  const ActionId a = *cell->bb->BeginAction({cell->session, "test.hypothesis", "none", tops[0]});
  Result<CommitReceipt> c = cell->bb->Commit(a, std::move(wrong));
  ASSERT_TRUE(c.ok());
  const EntityId fake = c->entities[0];
  const SimCell::Outcome r = cell->RunOn(range["range.verify_adjacent"], fake);
  ASSERT_FALSE(r.failed) << r.reason;
  s = cell->snapshot();
  EXPECT_EQ(s->Current(fake, "edge.adjacent_plane"), nullptr);  // rejected: holds no more
  EXPECT_EQ(s->History(fake, "edge.adjacent_plane").back()->status, DescriptorStatus::kRejected);
  EXPECT_EQ(s->Children(object, EntityKind::kSurface).size(), before);
}

}  // namespace
}  // namespace aex::knowledge_sources::tactile
