#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>

#include "../modeler/shapes.h"
#include "geometry/angles.h"
#include "knowledge_sources/integration/integrate.h"
#include "knowledge_sources/integration/source.h"
#include "modeler/features.h"
#include "modeler/mesh_export.h"
#include "rules/rulebook.h"

namespace aex::knowledge_sources::integration {
namespace {

using namespace aex::blackboard;
using geometry::Vec2;
using geometry::Vec3;

std::unique_ptr<Blackboard> OpenWithRules() {
  BlackboardOptions options;
  auto rules = rules::Rulebook::LoadDirectory(std::string(AEX_SOURCE_DIR) + "/rules");
  EXPECT_TRUE(rules.ok()) << rules.status().ToString();
  EXPECT_TRUE(rules->RegisterDescriptors(&options.registry).ok());
  return Blackboard::OpenInMemory(std::move(options));
}

struct Cell {
  SessionId session = 0;
  EntityId workspace = 0, object = 0;
};

Cell MakeObject(Blackboard& bb, const Vec3& position, const geometry::Box3& box) {
  Cell c;
  c.session = *bb.StartSession("integration");
  ActionId a = *bb.BeginAction({c.session, "vision.localize_objects", "vision", 0});
  ActionBatch b;
  EntityRef ws = b.NewEntity(EntityKind::kWorkspace, {}, "cell");
  EntityRef obj = b.NewEntity(EntityKind::kObject, ws, "o1");
  b.PostDescriptor(obj, "object.position", position);
  b.PostDescriptor(obj, "object.bbox", box);
  CommitReceipt r = *bb.Commit(a, std::move(b));
  c.workspace = r.entities[0];
  c.object = r.entities[1];
  return c;
}

// One sensing action that posts a new surface with a noisy estimate of `truth`, measured
// about `centre` with the given 1-sigma tilt and shift.
void Sense(Blackboard& bb, const Cell& c, const char* ks, const char* sensor,
           const geometry::Plane& truth, const Vec3& centre, double tilt, double shift,
           std::mt19937& rng, DescriptorStatus status = DescriptorStatus::kHypothesized) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vec3 d(g(rng), g(rng), g(rng));
  d -= d.dot(truth.normal()) * truth.normal();
  const Vec3 n = (truth.normal() + tilt * d).normalized();
  ActionId a = *bb.BeginAction({c.session, ks, sensor, c.object});
  ActionBatch b;
  EntityRef surface = b.NewEntity(EntityKind::kSurface, c.object, "");
  PostOptions o = PostOptions::WithStatus(status);
  o.uncertainty.covariance = {tilt * tilt, 0, 0, shift * shift};
  b.PostDescriptor(surface, "surface.plane",
                   *geometry::Plane::FromPointNormal(centre + shift * g(rng) * truth.normal(), n),
                   o);
  ASSERT_TRUE(bb.Commit(a, std::move(b)).ok());
}

// The centres of the faces of the exact model of `planes`.
std::vector<Vec3> FaceCentres(const std::vector<geometry::Plane>& planes) {
  modeler::Model m = modeler::BuildByClipping(modeler::ExactPlanes(planes));
  std::vector<Vec3> centre(planes.size(), Vec3::Zero());
  for (const auto& f : m.polyhedron.faces) {
    for (int v : f.loop) centre[f.plane] += m.polyhedron.vertices[v] / f.loop.size();
  }
  return centre;
}

TEST(IntegrationTest, TwoSensorsEstimatesOfTheExperiment1BlockFuseIntoTheTrueModel) {
  auto bb = OpenWithRules();
  const auto truth = modeler::testing::Experiment1Block();
  const auto centres = FaceCentres(truth);
  modeler::Model exact = modeler::BuildByClipping(modeler::ExactPlanes(truth));
  const geometry::Box3 box = exact.polyhedron.Bounds();
  Cell c = MakeObject(*bb, box.Center(), box);
  // Range measures every face three times (0.5 deg, 0.3 mm); force twice (2 deg, 1 mm).
  std::mt19937 rng(1);
  constexpr double deg = geometry::Radians(1);  // radians per degree
  for (size_t i = 0; i < truth.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      Sense(*bb, c, "range.surface_normal", "range", truth[i], centres[i], 0.5 * deg, 0.0003, rng);
    for (int k = 0; k < 2; ++k)
      Sense(*bb, c, "force.surface_normal", "force", truth[i], centres[i], 2 * deg, 0.001, rng);
  }
  ASSERT_EQ(bb->snapshot()->Children(c.object, EntityKind::kSurface).size(), truth.size() * 5);

  Result<Outcome> r = IntegrateObject(*bb, c.session, c.object);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->estimates, 40);
  EXPECT_EQ(r->surfaces, 8);
  EXPECT_EQ(r->merged, 32);
  EXPECT_EQ(r->model_status, modeler::ModelStatus::kOk) << r->model_message;
  EXPECT_EQ(r->category, "convex");
  EXPECT_EQ(r->vertices, 10);
  EXPECT_EQ(r->unconfirmed, 10);
  EXPECT_EQ(r->requests_posted, 10);

  // On the blackboard: eight live surfaces, the model with the truth's report features.
  Snapshot s = bb->snapshot();
  int live = 0;
  for (EntityId surface : s->Children(c.object, EntityKind::kSurface))
    live += s->Current(surface, "surface.plane") != nullptr;
  EXPECT_EQ(live, 8);
  const Descriptor* model = s->Current(c.object, "object.model");
  ASSERT_NE(model, nullptr);
  const auto j = nlohmann::json::parse(std::get<JsonText>(model->value).text);
  EXPECT_EQ(j["features"]["surfaces"], 8);
  EXPECT_EQ(j["features"]["vertices"], 10);
  EXPECT_EQ(j["features"]["edges"], 16);
  EXPECT_EQ(j["features"]["parallel_pairs"], 0);
  EXPECT_TRUE(j["complete"].get<bool>());
  EXPECT_EQ(model->provenance.knowledge_source, "integration.fuse");
  EXPECT_EQ(model->status, DescriptorStatus::kHypothesized);
  EXPECT_EQ(std::get<std::string>(s->Current(c.object, "object.category")->value), "convex");
  // Its vertices are within a millimetre of the truth.
  for (const auto& v : j["vertices"]) {
    const Vec3 x(v[0], v[1], v[2]);
    double nearest = 1;
    for (const Vec3& t : exact.polyhedron.vertices) nearest = std::min(nearest, (x - t).norm());
    EXPECT_LT(nearest, 0.001);
  }
  // Each step is an event: the fused planes, the superseded estimates, the model.
  int posted = 0, changed = 0;
  for (const Event& e : s->EventsSince(0)) {
    if (e.action != r->action) continue;
    posted += e.kind == EventKind::kDescriptorPosted;
    changed += e.kind == EventKind::kStatusChanged;
  }
  EXPECT_EQ(changed, 8 + 32);             // each fused surface's old estimate, and the merged ones
  EXPECT_EQ(posted, 8 + 1 + 10 + 1 + 1);  // planes, model, vertex requests, verification, category

  // Integrating again with nothing new changes nothing.
  const Seq before = bb->snapshot()->last_seq();
  Result<Outcome> again = IntegrateObject(*bb, c.session, c.object);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->merged, 0);
  EXPECT_FALSE(again->model_posted);
  EXPECT_EQ(again->requests_posted, 0);
  EXPECT_EQ(bb->snapshot()->last_seq(), before + 2);  // the action's start and finish only
}

TEST(IntegrationTest, VerifiedKnowledgeSurvivesAndHypothesesStayApart) {
  auto bb = OpenWithRules();
  const auto truth = modeler::testing::Box({0, 0, 0}, {0.04, 0.04, 0.04});
  const auto centres = FaceCentres(truth);
  Cell c = MakeObject(*bb, Vec3(0.02, 0.02, 0.02),
                      geometry::Box3(Vec3(0, 0, 0), Vec3(0.04, 0.04, 0.04)));
  std::mt19937 rng(3);
  constexpr double deg = geometry::Radians(1);  // radians per degree
  // The top: a hypothesis first, then a verified measurement of the same face.
  Sense(*bb, c, "tactile.adjacent_surface", "tactile", truth[5], centres[5], 1 * deg, 0.001, rng);
  Sense(*bb, c, "range.verify_surface", "range", truth[5], centres[5], 0.5 * deg, 0.0003, rng,
        DescriptorStatus::kVerified);
  // A side, hypothesized only.
  Sense(*bb, c, "tactile.adjacent_surface", "tactile", truth[1], centres[1], 1 * deg, 0.001, rng);
  Result<Outcome> r = IntegrateObject(*bb, c.session, c.object);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->surfaces, 2);
  EXPECT_EQ(r->merged, 1);
  Snapshot s = bb->snapshot();
  const auto surfaces = s->Children(c.object, EntityKind::kSurface);
  // The verified surface (the second) carries the fused, verified estimate.
  const Descriptor* top = s->Current(surfaces[1], "surface.plane");
  ASSERT_NE(top, nullptr);
  EXPECT_EQ(top->status, DescriptorStatus::kVerified);
  EXPECT_EQ(top->provenance.knowledge_source, "integration.fuse");
  EXPECT_EQ(s->Current(surfaces[0], "surface.plane"), nullptr);  // folded into it
  EXPECT_EQ(s->Current(surfaces[2], "surface.plane")->status, DescriptorStatus::kHypothesized);
  // Two planes inside the sensed box: a model the box closes, hypothesized and incomplete; its
  // features count only what was sensed (two surfaces, the edge between them, no vertex: each
  // corner there is where the box cuts), and no box corner is posted for verification.
  EXPECT_EQ(r->model_status, modeler::ModelStatus::kOk);
  EXPECT_EQ(r->category, "convex");
  const Descriptor* model = s->Current(c.object, "object.model");
  ASSERT_NE(model, nullptr);
  EXPECT_EQ(model->status, DescriptorStatus::kHypothesized);
  const auto j = nlohmann::json::parse(std::get<JsonText>(model->value).text);
  EXPECT_FALSE(j["complete"].get<bool>());
  EXPECT_EQ(j["features"]["surfaces"], 2);
  EXPECT_EQ(j["features"]["edges"], 1);
  EXPECT_EQ(j["features"]["vertices"], 0);
  int box_planes = 0;
  for (const auto& p : j["planes"]) box_planes += p["status"] == "bounding_box";
  EXPECT_EQ(box_planes, 6);
  // Between the true cube and the box with its 3-mm margin on every side.
  EXPECT_GT(j["features"]["volume_m3"].get<double>(), 0.04 * 0.04 * 0.04);
  EXPECT_LT(j["features"]["volume_m3"].get<double>(), 0.046 * 0.046 * 0.046);
  EXPECT_EQ(r->requests_posted, 0);
}

// A surface measured once on a few points that all lie on a verified face, its plane tilted
// 6 deg by the small patch (the fusion's gate keeps the two apart), is that face: superseded,
// and the model has the face's verified plane only. One whose points lie off the verified
// plane (a face of its own, 6 deg from it) stays.
void PostWithPoints(Blackboard& bb, const Cell& c, const char* ks, const geometry::Plane& plane,
                    const std::vector<Vec3>& points, DescriptorStatus status) {
  ActionId a = *bb.BeginAction({c.session, ks, "range", c.object});
  ActionBatch b;
  EntityRef surface = b.NewEntity(EntityKind::kSurface, c.object, "");
  PostOptions o = PostOptions::WithStatus(status);
  o.uncertainty.covariance = {1e-6, 0, 0, 1e-8};
  b.PostDescriptor(surface, "surface.plane", plane, o);
  b.PostDescriptor(surface, "surface.points", points);
  ASSERT_TRUE(bb.Commit(a, std::move(b)).ok());
}

// Every face of `truth` but the base, verified, with its points over its middle (20 mm square).
void PostVerifiedFaces(Blackboard& bb, const Cell& c, const std::vector<geometry::Plane>& truth) {
  const auto centres = FaceCentres(truth);
  for (size_t q = 0; q < truth.size(); ++q) {
    if (truth[q].normal().z() < -0.5) continue;
    const auto [u, v] = geometry::PlaneBasis(truth[q].normal());
    std::vector<Vec3> points;
    for (double a = -0.01; a <= 0.01; a += 0.005) {
      for (double b = -0.01; b <= 0.01; b += 0.005) points.push_back(centres[q] + a * u + b * v);
    }
    PostWithPoints(bb, c, "range.view_faces", truth[q], points, DescriptorStatus::kVerified);
  }
}

// Integrates the cube of PostVerifiedFaces with a patch posted last: `superseded`, the patch's
// plane superseded and the model of the five verified faces (every plane sensed); else the
// patch stays, hypothesized, a sixth plane of the model.
void ExpectTheLastPatch(Blackboard& bb, const Cell& c, bool superseded) {
  Result<Outcome> r = IntegrateObject(bb, c.session, c.object);
  ASSERT_TRUE(r.ok());
  Snapshot s = bb.snapshot();
  const auto surfaces = s->Children(c.object, EntityKind::kSurface);
  const Descriptor* patch = s->Current(surfaces.back(), "surface.plane");
  const auto j =
      nlohmann::json::parse(std::get<JsonText>(s->Current(c.object, "object.model")->value).text);
  int sensed = 0;
  for (const auto& p : j["planes"]) sensed += p["status"] != "bounding_box";
  const int faces = superseded ? 5 : 6;
  EXPECT_EQ(r->surfaces, faces);
  EXPECT_EQ(sensed, faces);
  if (superseded) {
    EXPECT_EQ(patch, nullptr);
    const std::vector<const Descriptor*> history = s->History(surfaces.back(), "surface.plane");
    ASSERT_FALSE(history.empty());
    EXPECT_EQ(history.back()->status, DescriptorStatus::kSuperseded);
  } else {
    ASSERT_NE(patch, nullptr);
    EXPECT_EQ(patch->status, DescriptorStatus::kHypothesized);
  }
}

void ExpectTheTiltedPatch(bool on_the_face) {
  auto bb = OpenWithRules();
  const auto truth = modeler::testing::Box({0, 0, 0}, {0.04, 0.04, 0.04});
  Cell c = MakeObject(*bb, Vec3(0.02, 0.02, 0.02),
                      geometry::Box3(Vec3(0, 0, 0), Vec3(0.04, 0.04, 0.04)));
  PostVerifiedFaces(*bb, c, truth);
  // The +x side (x = 0.04) measured again low down by a patch 4 mm across, its plane tilted
  // 6 deg about the y axis through the patch.
  const Vec3 at(0.04, 0.02, 0.008);
  const double tilt = geometry::Radians(6);
  const Vec3 n(std::cos(tilt), 0, std::sin(tilt));
  std::vector<Vec3> points;
  for (double y = -0.002; y <= 0.002; y += 0.001) {
    for (double z = -0.002; z <= 0.002; z += 0.001) {
      Vec3 x = at + Vec3(0, y, z);
      // On the side's plane, or 1.5 mm and more inside it (a face of its own).
      if (!on_the_face) x.x() -= (x - at).dot(Vec3(0, 0, 1)) * std::tan(tilt) + 0.0015;
      points.push_back(x);
    }
  }
  const geometry::Plane tilted = *geometry::Plane::FromPointNormal(at, n);
  PostWithPoints(*bb, c, "range.side_surfaces", tilted, points, DescriptorStatus::kHypothesized);
  ExpectTheLastPatch(*bb, c, on_the_face);
}

TEST(IntegrationTest, ASurfaceWhosePointsLieOnAVerifiedFaceIsThatFace) {
  ExpectTheTiltedPatch(true);
}

TEST(IntegrationTest, ASurfaceWhosePointsLieOffTheVerifiedFaceStaysApart) {
  ExpectTheTiltedPatch(false);
}

// A surface measured once by a patch 3 mm across at the cube's vertical edge (x = y = 0.04),
// its plane 22 deg from the +x side toward the +y: with its points on the two verified sides
// (half on each, within the laser's noise), a patch that straddled their edge; with all of them
// on the +x side, one at its edge: superseded either way. With its points 1 mm and more inside
// both (on a chamfer of its own), it stays.
enum class Patch { kAcrossTheEdge, kOnOneSide, kInside };
void ExpectThePatchAtTheEdge(Patch where) {
  const bool across_the_edge = where != Patch::kInside;
  auto bb = OpenWithRules();
  const auto truth = modeler::testing::Box({0, 0, 0}, {0.04, 0.04, 0.04});
  Cell c = MakeObject(*bb, Vec3(0.02, 0.02, 0.02),
                      geometry::Box3(Vec3(0, 0, 0), Vec3(0.04, 0.04, 0.04)));
  PostVerifiedFaces(*bb, c, truth);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.00005);
  std::vector<Vec3> points;
  for (double z : {0.0185, 0.02, 0.0215}) {
    const double inside = across_the_edge ? 0 : 0.001;
    points.push_back(Vec3(0.04 - inside + noise(rng), 0.0385 - inside, z));
    if (where == Patch::kOnOneSide)
      points.push_back(Vec3(0.04 + noise(rng), 0.0375, z));
    else
      points.push_back(Vec3(0.0385 - inside, 0.04 - inside + noise(rng), z));
  }
  const double turn = geometry::Radians(22);
  const geometry::Plane blend = *geometry::Plane::FromPointNormal(
      Vec3(0.0395, 0.0395, 0.02), Vec3(std::cos(turn), std::sin(turn), 0));
  PostWithPoints(*bb, c, "range.side_surfaces", blend, points, DescriptorStatus::kHypothesized);
  ExpectTheLastPatch(*bb, c, across_the_edge);
}

TEST(IntegrationTest, ASmallPatchWhosePointsLieOnTwoVerifiedFacesStraddledTheirEdge) {
  ExpectThePatchAtTheEdge(Patch::kAcrossTheEdge);
}

TEST(IntegrationTest, ASmallPatchWhosePointsLieOnOneVerifiedFaceFarFromItsPlaneIsThatFace) {
  ExpectThePatchAtTheEdge(Patch::kOnOneSide);
}

TEST(IntegrationTest, ASmallPatchWhosePointsLieInsideTheVerifiedFacesStays) {
  ExpectThePatchAtTheEdge(Patch::kInside);
}

// Two corners 10 mm apart on one edge, fixed by planes a small patch each measured (2 deg and
// 1 mm), stay two vertices: the integration merges vertices within 2 sigmas of the planes'
// uncertainty. The block's vertical edge at x = y = 0 runs between a face sloping 15 deg up
// and one 30 deg under, both across the corner; at 3 sigmas its two ends were one vertex.
TEST(IntegrationTest, CornersTenMillimetresApartOnAnUncertainEdgeStayTwoVertices) {
  auto bb = OpenWithRules();
  const geometry::Box3 box(Vec3(0, 0, 0), Vec3(0.06, 0.06, 0.05));
  Cell c = MakeObject(*bb, box.Center(), box);
  const auto post = [&](const Vec3& normal, const Vec3& through, double sigma_n, double sigma_d) {
    ActionId a = *bb->BeginAction({c.session, "range.view_faces", "range", c.object});
    ActionBatch b;
    EntityRef surface = b.NewEntity(EntityKind::kSurface, c.object, "");
    PostOptions o = PostOptions::WithStatus(DescriptorStatus::kVerified);
    o.uncertainty.covariance = {sigma_n * sigma_n, 0, 0, sigma_d * sigma_d};
    b.PostDescriptor(surface, "surface.plane",
                     *geometry::Plane::FromPointNormal(through, normal.normalized()), o);
    ASSERT_TRUE(bb->Commit(a, std::move(b)).ok());
  };
  const double precise = geometry::Radians(0.2), small_patch = geometry::Radians(2);
  post(-Vec3::UnitX(), Vec3::Zero(), precise, 0.0002);
  post(-Vec3::UnitY(), Vec3::Zero(), precise, 0.0002);
  post(Vec3::UnitX(), Vec3(0.06, 0, 0), precise, 0.0002);
  post(Vec3::UnitY(), Vec3(0, 0.06, 0), precise, 0.0002);
  post(Vec3::UnitZ(), Vec3(0, 0, 0.05), precise, 0.0002);
  post(-Vec3::UnitZ(), Vec3::Zero(), precise, 0.0002);
  const Vec3 out = Vec3(-1, -1, 0).normalized();
  const double up = geometry::Radians(15), under = geometry::Radians(30);
  post(std::cos(up) * out + std::sin(up) * Vec3::UnitZ(), Vec3(0, 0, 0.035), small_patch, 0.001);
  post(std::cos(under) * out - std::sin(under) * Vec3::UnitZ(), Vec3(0, 0, 0.025), small_patch,
       0.001);
  Result<Outcome> r = IntegrateObject(*bb, c.session, c.object);
  ASSERT_TRUE(r.ok());
  const auto j = nlohmann::json::parse(
      std::get<JsonText>(bb->snapshot()->Current(c.object, "object.model")->value).text);
  int at_top = 0, at_bottom = 0;
  for (const auto& v : j["vertices"]) {
    const Vec3 x(v[0], v[1], v[2]);
    at_top += (x - Vec3(0, 0, 0.035)).norm() < 0.002;
    at_bottom += (x - Vec3(0, 0, 0.025)).norm() < 0.002;
  }
  EXPECT_EQ(at_top, 1);
  EXPECT_EQ(at_bottom, 1);
  EXPECT_EQ(j["features"]["surfaces"], 8);
}

TEST(IntegrationTest, CategoriesFromComplianceHeightAndRejectedVertices) {
  constexpr double deg = geometry::Radians(1);  // radians per degree
  {
    // A foam block: soft under the force sensor.
    auto bb = OpenWithRules();
    Cell c = MakeObject(*bb, Vec3(0.05, 0.05, 0.02),
                        geometry::Box3(Vec3(0.03, 0.03, 0), Vec3(0.07, 0.07, 0.04)));
    ActionId a = *bb->BeginAction({c.session, "force.compliance", "force", c.object});
    ActionBatch b;
    b.PostDescriptor(c.object, "object.compliance", 800.0);
    ASSERT_TRUE(bb->Commit(a, std::move(b)).ok());
    EXPECT_EQ(IntegrateObject(*bb, c.session, c.object)->category, "compliant");
  }
  {
    // A key: 3 mm high.
    auto bb = OpenWithRules();
    Cell c = MakeObject(*bb, Vec3(0.05, 0.05, 0.0015),
                        geometry::Box3(Vec3(0.03, 0.04, 0), Vec3(0.09, 0.06, 0.003)));
    EXPECT_EQ(IntegrateObject(*bb, c.session, c.object)->category, "thin");
  }
  {
    // A box whose sensed corner turns out empty: the model implies a vertex that is not there.
    auto bb = OpenWithRules();
    const auto truth = modeler::testing::Box({0, 0, 0}, {0.04, 0.04, 0.04});
    const auto centres = FaceCentres(truth);
    Cell c = MakeObject(*bb, Vec3(0.02, 0.02, 0.02),
                        geometry::Box3(Vec3(0, 0, 0), Vec3(0.04, 0.04, 0.04)));
    std::mt19937 rng(9);
    for (size_t i = 0; i < truth.size(); ++i)
      Sense(*bb, c, "range.surface_normal", "range", truth[i], centres[i], 0.2 * deg, 0.0002, rng);
    Result<Outcome> first = IntegrateObject(*bb, c.session, c.object);
    ASSERT_TRUE(first.ok());
    EXPECT_EQ(first->category, "convex");
    EXPECT_EQ(first->requests_posted, 8);
    // Touch finds the corner (0.04, 0.04, 0.04) missing: reject that hypothesis.
    Snapshot s = bb->snapshot();
    DescriptorId corner = 0;
    for (EntityId surface : s->Children(c.object, EntityKind::kSurface)) {
      for (EntityId v : s->Children(surface, EntityKind::kVertex)) {
        const Descriptor* d = s->Current(v, "vertex.location");
        if (d && (std::get<Vec3>(d->value) - Vec3(0.04, 0.04, 0.04)).norm() < 0.002) corner = d->id;
      }
    }
    ASSERT_NE(corner, 0);
    ActionId a = *bb->BeginAction({c.session, "tactile.vertex", "tactile", c.object});
    ActionBatch b;
    b.ChangeStatus(corner, DescriptorStatus::kRejected, "no material at the corner");
    ASSERT_TRUE(bb->Commit(a, std::move(b)).ok());
    Result<Outcome> second = IntegrateObject(*bb, c.session, c.object);
    EXPECT_EQ(second->category, "concave");
    EXPECT_EQ(second->unconfirmed, 7);
    EXPECT_EQ(std::get<std::string>(bb->snapshot()->Current(c.object, "object.category")->value),
              "concave");
  }
}

TEST(IntegrationTest, PointsTouchedOutsideTheConvexModelMakeAConcaveModel) {
  // Experiment 3's object: each face measured by the laser at three points about its middle.
  auto bb = OpenWithRules();
  std::vector<std::vector<modeler::SensedPlane>> cells;
  for (const auto& c : modeler::testing::Experiment3Cells())
    cells.push_back(modeler::ExactPlanes(c));
  const modeler::Model truth = modeler::BuildUnion(cells);
  ASSERT_TRUE(truth.ok());
  const geometry::Box3 box = truth.polyhedron.Bounds();
  Cell c = MakeObject(*bb, box.Center(), box);
  std::vector<const modeler::Triangle*> largest(truth.polyhedron.planes.size(), nullptr);
  const auto triangles = modeler::Triangulate(truth.polyhedron);
  auto area = [&](const modeler::Triangle& t) {
    const auto& v = truth.polyhedron.vertices;
    return (v[t.vertices[1]] - v[t.vertices[0]]).cross(v[t.vertices[2]] - v[t.vertices[0]]).norm();
  };
  for (const auto& t : triangles) {
    if (!largest[t.plane] || area(t) > area(*largest[t.plane])) largest[t.plane] = &t;
  }
  for (size_t q = 0; q < truth.polyhedron.planes.size(); ++q) {
    const auto& v = truth.polyhedron.vertices;
    const auto& t = *largest[q];
    const Vec3 centre = (v[t.vertices[0]] + v[t.vertices[1]] + v[t.vertices[2]]) / 3.0;
    std::vector<Vec3> points;
    for (int k : t.vertices) points.push_back(centre + (v[k] - centre) / 3.0);
    ActionId a = *bb->BeginAction({c.session, "range.surface_normal", "range", c.object});
    ActionBatch b;
    EntityRef surface = b.NewEntity(EntityKind::kSurface, c.object, "");
    PostOptions o;
    o.uncertainty.covariance = {1e-6, 0, 0, 1e-8};
    b.PostDescriptor(surface, "surface.plane", truth.polyhedron.planes[q], o);
    b.PostDescriptor(surface, "surface.points", points);
    ASSERT_TRUE(bb->Commit(a, std::move(b)).ok());
  }
  Result<Outcome> r = IntegrateObject(*bb, c.session, c.object);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->concave_evidence);
  EXPECT_TRUE(r->concave_model);
  EXPECT_EQ(r->category, "concave");
  EXPECT_EQ(r->vertices, 14);
  const auto j = nlohmann::json::parse(
      std::get<JsonText>(bb->snapshot()->Current(c.object, "object.model")->value).text);
  EXPECT_EQ(j["features"]["surfaces"], 9);
  EXPECT_EQ(j["features"]["vertices"], 14);
  EXPECT_EQ(j["features"]["parallel_pairs"], 4);
}

// The six faces of a 40 x 40 mm block 30 mm high about (0.1, 0.1).
std::vector<geometry::Plane> BlockFaces() {
  return {*geometry::Plane::Create(Vec3::UnitX(), 0.12),
          *geometry::Plane::Create(-Vec3::UnitX(), -0.08),
          *geometry::Plane::Create(Vec3::UnitY(), 0.12),
          *geometry::Plane::Create(-Vec3::UnitY(), -0.08),
          *geometry::Plane::Create(Vec3::UnitZ(), 0.030),
          *geometry::Plane::Create(-Vec3::UnitZ(), 0)};
}

// A box from coarse scans can stop short of a sloped top's peak: the points measured on the
// top are inside the object, so the model reaches the measured top, not the box's lid.
TEST(IntegrationTest, WhatWasMeasuredAboveTheBoxIsInsideTheModel) {
  auto bb = OpenWithRules();
  // A 40 x 40 mm block 30 mm high, its box believed 22 mm high.
  Cell c = MakeObject(*bb, Vec3(0.1, 0.1, 0.015),
                      geometry::Box3(Vec3(0.08, 0.08, 0), Vec3(0.12, 0.12, 0.022)));
  const std::vector<geometry::Plane> faces = BlockFaces();
  for (const geometry::Plane& f : faces) {
    ActionId a = *bb->BeginAction({c.session, "range.surface_normal", "range", c.object});
    ActionBatch b;
    EntityRef surface = b.NewEntity(EntityKind::kSurface, c.object, "");
    PostOptions o;
    o.uncertainty.covariance = {1e-6, 0, 0, 1e-8};
    b.PostDescriptor(surface, "surface.plane", f, o);
    // Three points about the face's middle.
    const Vec3 mid =
        Vec3(0.1, 0.1, 0.015) + (f.offset() - f.normal().dot(Vec3(0.1, 0.1, 0.015))) * f.normal();
    const Vec3 u = f.normal()
                       .cross(std::abs(f.normal().z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX())
                       .normalized();
    const Vec3 v = f.normal().cross(u);
    b.PostDescriptor(surface, "surface.points",
                     std::vector<Vec3>{mid + 0.005 * u, mid - 0.005 * u, mid + 0.005 * v});
    ASSERT_TRUE(bb->Commit(a, std::move(b)).ok());
  }
  ASSERT_TRUE(IntegrateObject(*bb, c.session, c.object).ok());
  const auto j = nlohmann::json::parse(
      std::get<JsonText>(bb->snapshot()->Current(c.object, "object.model")->value).text);
  EXPECT_EQ(j["features"]["surfaces"], 6);
  EXPECT_EQ(j["features"]["vertices"], 8);
  EXPECT_NEAR(j["features"]["volume_m3"].get<double>(), 0.04 * 0.04 * 0.03, 1e-7);
}

// A block whose box fell 6 mm short on its -x side (3 mm beyond the box's margin), all six
// faces measured: the box's side cuts a slab off the model until a view of the laser aimed at
// that side finds only the faces measured elsewhere; then the side is no face, and the
// measured -x face bounds the model.
TEST(IntegrationTest, ABoxSideAViewFoundNoFaceOnGivesWayToTheMeasuredFaces) {
  auto bb = OpenWithRules();
  Cell c = MakeObject(*bb, Vec3(0.1, 0.1, 0.015),
                      geometry::Box3(Vec3(0.086, 0.08, 0), Vec3(0.12, 0.12, 0.03)));
  for (const geometry::Plane& f : BlockFaces()) {
    ActionId a = *bb->BeginAction({c.session, "range.surface_normal", "range", c.object});
    ActionBatch b;
    PostOptions o = PostOptions::WithStatus(DescriptorStatus::kVerified);
    o.uncertainty.covariance = {1e-6, 0, 0, 1e-8};
    b.PostDescriptor(b.NewEntity(EntityKind::kSurface, c.object, ""), "surface.plane", f, o);
    ASSERT_TRUE(bb->Commit(a, std::move(b)).ok());
  }
  const auto model = [&] {
    EXPECT_TRUE(IntegrateObject(*bb, c.session, c.object).ok());
    return nlohmann::json::parse(
        std::get<JsonText>(bb->snapshot()->Current(c.object, "object.model")->value).text);
  };
  const auto box_planes = [](const nlohmann::json& m) {
    int n = 0;
    for (const auto& p : m["planes"]) n += p["status"] == "bounding_box";
    return n;
  };
  nlohmann::json before = model();
  EXPECT_NEAR(before["features"]["volume_m3"].get<double>(), 0.037 * 0.04 * 0.03, 1e-7);
  EXPECT_GE(box_planes(before), 1);
  // The view, as range.view_faces records it: aimed at the -x side, only known faces seen.
  {
    ActionId a = *bb->BeginAction({c.session, "range.view_faces", "range", c.object});
    ActionBatch b;
    const nlohmann::json views =
        nlohmann::json::array({{{"face", {{"point", {0.083, 0.1, 0.015}}, {"normal", {-1, 0, 0}}}},
                                {"outcome", "confirmed"}}});
    b.PostDescriptor(c.object, "object.views", JsonText{views.dump()});
    ASSERT_TRUE(bb->Commit(a, std::move(b)).ok());
  }
  nlohmann::json after = model();
  EXPECT_EQ(after["features"]["surfaces"], 6);
  EXPECT_EQ(after["features"]["vertices"], 8);
  EXPECT_NEAR(after["features"]["volume_m3"].get<double>(), 0.04 * 0.04 * 0.03, 1e-7);
}

// The block with every face verified, and one estimate more of its +x side, tilted 6 deg and
// its points 2 mm beyond the side (a scan line's patch that reached over the edge): the model
// has no face on it (the verified side bounds the block first), and the verification asks for
// it where it was measured (before, nothing asked, and it stood hypothesized for good).
TEST(IntegrationTest, AnEstimateTheModelHasNoFaceOnIsAskedToBeVerifiedWhereItWasMeasured) {
  auto bb = OpenWithRules();
  Cell c = MakeObject(*bb, Vec3(0.1, 0.1, 0.015),
                      geometry::Box3(Vec3(0.08, 0.08, 0), Vec3(0.12, 0.12, 0.03)));
  const auto post = [&](const geometry::Plane& plane, const std::vector<Vec3>& points,
                        DescriptorStatus status) {
    ActionId a = *bb->BeginAction({c.session, "range.side_surfaces", "range", c.object});
    ActionBatch b;
    EntityRef surface = b.NewEntity(EntityKind::kSurface, c.object, "");
    PostOptions o = PostOptions::WithStatus(status);
    o.uncertainty.covariance = {1e-4, 0, 0, 1e-6};
    b.PostDescriptor(surface, "surface.plane", plane, o);
    if (!points.empty()) b.PostDescriptor(surface, "surface.points", points);
    CommitReceipt r = *bb->Commit(a, std::move(b));
    return r.entities[0];
  };
  for (const geometry::Plane& f : BlockFaces()) post(f, {}, DescriptorStatus::kVerified);
  const Vec3 n = Vec3(std::cos(geometry::Radians(6)), std::sin(geometry::Radians(6)), 0);
  std::vector<Vec3> points;
  for (double y : {0.09, 0.1, 0.11}) {
    for (double z : {0.01, 0.02}) points.push_back(Vec3(0.122 - (y - 0.1) * n.y() / n.x(), y, z));
  }
  const EntityId extra = post(*geometry::Plane::FromPointNormal(points[0], n), points,
                              DescriptorStatus::kHypothesized);
  ASSERT_TRUE(IntegrateObject(*bb, c.session, c.object).ok());
  const auto snapshot = bb->snapshot();
  const nlohmann::json m = nlohmann::json::parse(
      std::get<JsonText>(snapshot->Current(c.object, "object.model")->value).text);
  EXPECT_EQ(m["features"]["surfaces"], 6);
  const nlohmann::json v = nlohmann::json::parse(
      std::get<JsonText>(snapshot->Current(c.object, "object.verification")->value).text);
  int asked = 0;
  for (const nlohmann::json& f : v["faces"]) {
    if (f.value("surface", EntityId{0}) != extra) continue;
    ++asked;
    EXPECT_EQ(f["reason"], "measured once, not verified, and the model has no face on it");
    EXPECT_NEAR(f["point"][1].get<double>(), 0.1, 1e-6);
    EXPECT_NEAR(f["point"][2].get<double>(), 0.015, 1e-6);
    EXPECT_GT(Vec3(f["normal"][0], f["normal"][1], f["normal"][2]).dot(n), 0.9999);
  }
  EXPECT_EQ(asked, 1) << v.dump();
}

// An L 30 mm high turned 15 deg, every face measured (its plane and a point on it, the top and
// the base at both arms), in a box whose +y side stops 3.5 mm short of the L's highest corner:
// with the box's 3 mm margin its side cuts a sliver 0.5 mm deep and 2 mm wide off that corner,
// 30 mm tall but too narrow to verify. The model, from the evidence (the L is concave), gives the
// side way: the L's 8 surfaces and 12 vertices, no box plane left.
TEST(IntegrationTest, ANarrowSliverABoxSideCutsOffAConcaveModelGivesWay) {
  auto bb = OpenWithRules();
  const Eigen::Rotation2Dd turn(geometry::Radians(15));
  const Vec2 at(0.12, 0.11);
  std::vector<Vec2> outline;  // counter-clockwise
  for (const Vec2& v : std::vector<Vec2>{{-0.03, -0.02},
                                         {0.03, -0.02},
                                         {0.03, 0.0},
                                         {-0.01, 0.0},
                                         {-0.01, 0.025},
                                         {-0.03, 0.025}})
    outline.push_back(at + turn * v);
  geometry::Box3 box;
  for (const Vec2& v : outline) box.Extend(Vec3(v.x(), v.y(), 0));
  box.Extend(Vec3(at.x(), at.y(), 0.03));
  box = geometry::Box3(box.min(), box.max() - Vec3(0, 0.0035, 0));
  Cell c = MakeObject(*bb, Vec3(at.x(), at.y(), 0.03), box);
  const auto post = [&](const geometry::Plane& plane, const std::vector<Vec3>& points) {
    ActionId a = *bb->BeginAction({c.session, "range.side_surfaces", "range", c.object});
    ActionBatch b;
    EntityRef surface = b.NewEntity(EntityKind::kSurface, c.object, "");
    PostOptions o = PostOptions::WithStatus(DescriptorStatus::kVerified);
    o.uncertainty.covariance = {1e-6, 0, 0, 1e-8};
    b.PostDescriptor(surface, "surface.plane", plane, o);
    b.PostDescriptor(surface, "surface.points", points);
    ASSERT_TRUE(bb->Commit(a, std::move(b)).ok());
  };
  for (size_t i = 0; i < outline.size(); ++i) {
    const Vec2 a = outline[i], b = outline[(i + 1) % outline.size()];
    const Vec2 d = (b - a).normalized(), n(d.y(), -d.x());
    // The short arm's end measured near its lower corner (what was measured extends the box).
    const Vec2 m = i == 4 ? Vec2(a + 0.85 * (b - a)) : Vec2(0.5 * (a + b));
    post(*geometry::Plane::Create(Vec3(n.x(), n.y(), 0), n.dot(a)), {Vec3(m.x(), m.y(), 0.015)});
  }
  const Vec2 long_arm = at + turn * Vec2(0, -0.01), short_arm = at + turn * Vec2(-0.02, 0.012);
  post(*geometry::Plane::Create(Vec3::UnitZ(), 0.03),
       {Vec3(long_arm.x(), long_arm.y(), 0.03), Vec3(short_arm.x(), short_arm.y(), 0.03)});
  post(*geometry::Plane::Create(-Vec3::UnitZ(), 0),
       {Vec3(long_arm.x(), long_arm.y(), 0), Vec3(short_arm.x(), short_arm.y(), 0)});
  ASSERT_TRUE(IntegrateObject(*bb, c.session, c.object).ok());
  const nlohmann::json m = nlohmann::json::parse(
      std::get<JsonText>(bb->snapshot()->Current(c.object, "object.model")->value).text);
  EXPECT_EQ(m["features"]["surfaces"], 8) << m.dump();
  EXPECT_EQ(m["features"]["vertices"], 12);
  for (const auto& p : m["planes"]) EXPECT_NE(p["status"], "bounding_box") << p.dump();
}

// A notch (two towers 40 mm tall on a middle 15 mm tall, 70 x 30 mm) whose faces the laser
// measured, each at points over all of it, but for `unmeasured` (its outward normal and
// offset): the integration's verification, parsed.
nlohmann::json VerificationOfANotch(const Vec3& unmeasured_normal, double unmeasured_offset,
                                    std::vector<EntityId>* surfaces) {
  auto bb = OpenWithRules();
  using modeler::testing::Box;
  std::vector<std::vector<modeler::SensedPlane>> cells;
  for (const auto& c : {Box({0, 0, 0}, {0.02, 0.03, 0.04}), Box({0.02, 0, 0}, {0.05, 0.03, 0.015}),
                        Box({0.05, 0, 0}, {0.07, 0.03, 0.04})})
    cells.push_back(modeler::ExactPlanes(c));
  const modeler::Model truth = modeler::BuildUnion(cells);
  EXPECT_TRUE(truth.ok());
  const auto& poly = truth.polyhedron;
  Cell c = MakeObject(*bb, Vec3(0.035, 0.015, 0.04), poly.Bounds());
  std::vector<std::vector<Vec3>> points(poly.planes.size());
  for (const modeler::Triangle& t : modeler::Triangulate(poly)) {
    const Vec3 centre = (poly.vertices[t.vertices[0]] + poly.vertices[t.vertices[1]] +
                         poly.vertices[t.vertices[2]]) /
                        3.0;
    points[t.plane].push_back(centre);
    for (int k : t.vertices) points[t.plane].push_back(centre + (poly.vertices[k] - centre) / 2.0);
  }
  for (size_t q = 0; q < poly.planes.size(); ++q) {
    if (poly.planes[q].normal().dot(unmeasured_normal) > 0.999 &&
        std::abs(poly.planes[q].offset() - unmeasured_offset) < 1e-9)
      continue;
    ActionId a = *bb->BeginAction({c.session, "range.view_faces", "range", c.object});
    ActionBatch b;
    EntityRef surface = b.NewEntity(EntityKind::kSurface, c.object, "");
    PostOptions o = PostOptions::WithStatus(DescriptorStatus::kVerified);
    o.uncertainty.covariance = {1e-6, 0, 0, 1e-8};
    b.PostDescriptor(surface, "surface.plane", poly.planes[q], o);
    b.PostDescriptor(surface, "surface.points", points[q]);
    CommitReceipt r = *bb->Commit(a, std::move(b));
    surfaces->push_back(r.entities[0]);
  }
  EXPECT_TRUE(IntegrateObject(*bb, c.session, c.object).ok());
  return nlohmann::json::parse(
      std::get<JsonText>(bb->snapshot()->Current(c.object, "object.verification")->value).text);
}

// The notch with the far tower's inner wall unmeasured: the model fills the notch (the far
// tower's top is in the cell over it), and the near tower's inner wall, with that material in
// front of it, asks for the face across from it: facing back at it (-x), 15 mm in front of it,
// as tall and as wide as the wall was measured, a part to look at. The notch's floor, with the
// material above it, asks for nothing: the laser does not look up at a face across from it.
TEST(IntegrationTest, AWallWithTheModelsMaterialInFrontOfItAsksForTheFaceAcrossFromIt) {
  std::vector<EntityId> surfaces;
  const nlohmann::json v = VerificationOfANotch(-Vec3::UnitX(), -0.05, &surfaces);
  std::vector<nlohmann::json> across;
  for (const nlohmann::json& f : v["faces"]) {
    if (f.contains("across")) across.push_back(f);
  }
  ASSERT_EQ(across.size(), 1u) << v.dump();
  const nlohmann::json& f = across[0];
  EXPECT_NEAR(f["normal"][0].get<double>(), -1, 1e-9);
  EXPECT_NEAR(f["point"][0].get<double>(), 0.035, 1e-6);
  EXPECT_NEAR(f["point"][2].get<double>(), 0.0275, 0.002);
  EXPECT_TRUE(f["part"].get<bool>());
  EXPECT_NE(std::find(surfaces.begin(), surfaces.end(), f["across"].get<EntityId>()),
            surfaces.end());
  for (const nlohmann::json& corner : f["corners"]) {
    EXPECT_NEAR(corner[0].get<double>(), 0.035, 1e-6);
    EXPECT_GT(corner[2].get<double>(), 0.015);
    EXPECT_LT(corner[2].get<double>(), 0.04);
  }
  EXPECT_TRUE(f["reason"].get<std::string>().starts_with("across from it: ")) << f.dump();
}

// The notch with its floor unmeasured and both towers' inner walls measured: the model fills
// the notch down to the table (the middle's sides are in the cell), and the walls, each with
// the other across, ask for the floor between them: facing up, below the lowest of their
// readings with material in front, from wall to wall (1 mm in from each).
TEST(IntegrationTest, TwoWallsFacingAcrossTheModelsMaterialAskForTheFloorBetweenThem) {
  std::vector<EntityId> surfaces;
  const nlohmann::json v = VerificationOfANotch(Vec3::UnitZ(), 0.015, &surfaces);
  std::vector<nlohmann::json> across;
  for (const nlohmann::json& f : v["faces"]) {
    if (f.contains("across")) across.push_back(f);
  }
  ASSERT_EQ(across.size(), 1u) << v.dump();
  const nlohmann::json& f = across[0];
  EXPECT_NEAR(f["normal"][2].get<double>(), 1, 1e-9);
  EXPECT_FALSE(f["part"].get<bool>());
  double lo = 1, hi = 0;
  for (const nlohmann::json& corner : f["corners"]) {
    lo = std::min(lo, corner[0].get<double>());
    hi = std::max(hi, corner[0].get<double>());
    EXPECT_GT(corner[2].get<double>(), 0.015);
    EXPECT_LT(corner[2].get<double>(), 0.025);
  }
  EXPECT_NEAR(lo, 0.021, 1e-6);
  EXPECT_NEAR(hi, 0.049, 1e-6);
  EXPECT_TRUE(f["reason"].get<std::string>().starts_with("the floor between it and surface "))
      << f.dump();
}

// A side measured 6 mm beyond the object's box: a coarse box before any contact (no doubt);
// after the wrist pressed the object, the doubt that it moved, with what was detected and the
// contact; raised once for that contact, and raised again (superseding the check that stood)
// after the next one.
TEST(IntegrationTest, AContradictionAfterAContactRaisesTheDoubtThatTheObjectMoved) {
  auto bb = OpenWithRules();
  Cell c = MakeObject(*bb, Vec3(0.1, 0.1, 0.015),
                      geometry::Box3(Vec3(0.08, 0.08, 0), Vec3(0.12, 0.12, 0.03)));
  const auto side = [&](double x) {
    ActionId a = *bb->BeginAction({c.session, "range.side_surfaces", "range", c.object});
    ActionBatch b;
    EntityRef surface = b.NewEntity(EntityKind::kSurface, c.object, "");
    b.PostDescriptor(surface, "surface.plane", *geometry::Plane::Create(Vec3::UnitX(), x));
    b.PostDescriptor(surface, "surface.points",
                     std::vector<Vec3>{{x, 0.095, 0.01}, {x, 0.105, 0.02}, {x, 0.1, 0.015}});
    ASSERT_TRUE(bb->Commit(a, std::move(b)).ok());
  };
  const auto press = [&] {
    ActionId a = *bb->BeginAction({c.session, "force.compliance", "force", c.object});
    ActionBatch b;
    b.PostDescriptor(c.object, "object.compliance", 200000.0);
    EXPECT_TRUE(bb->Commit(a, std::move(b)).ok());
    return a;
  };
  side(0.126);
  ASSERT_TRUE(IntegrateObject(*bb, c.session, c.object).ok());
  EXPECT_EQ(bb->snapshot()->Current(c.object, "object.pose_doubt"), nullptr);

  const ActionId pressed = press();
  side(0.1261);
  Result<Outcome> out = IntegrateObject(*bb, c.session, c.object);
  ASSERT_TRUE(out.ok());
  EXPECT_TRUE(out->pose_doubt);
  const Descriptor* doubt = bb->snapshot()->Current(c.object, "object.pose_doubt");
  ASSERT_NE(doubt, nullptr);
  const auto j = nlohmann::json::parse(std::get<JsonText>(doubt->value).text);
  EXPECT_NE(j["detected"].get<std::string>().find("lie 6.1 mm outside the object's box "
                                                  "(vision.localize_objects)"),
            std::string::npos)
      << j.dump();
  EXPECT_NEAR(j["by_m"].get<double>(), 0.0061, 1e-6);
  EXPECT_EQ(j["contacts"], nlohmann::json::array({pressed}));
  // The same contact raises no second doubt.
  side(0.1262);
  out = IntegrateObject(*bb, c.session, c.object);
  ASSERT_TRUE(out.ok());
  EXPECT_FALSE(out->pose_doubt);

  // Seen where it was (as vision.check_pose posts it); a new press, a new contradiction: the
  // check no longer stands.
  {
    ActionId a = *bb->BeginAction({c.session, "vision.check_pose", "vision", c.object});
    ActionBatch b;
    b.PostDescriptor(c.object, "object.pose_check", JsonText{R"({"moved": false})"},
                     PostOptions::WithStatus(DescriptorStatus::kVerified));
    b.ChangeStatus(doubt->id, DescriptorStatus::kRejected, "seen where it was");
    ASSERT_TRUE(bb->Commit(a, std::move(b)).ok());
  }
  press();
  side(0.1263);
  out = IntegrateObject(*bb, c.session, c.object);
  ASSERT_TRUE(out.ok());
  EXPECT_TRUE(out->pose_doubt);
  EXPECT_EQ(bb->snapshot()->Current(c.object, "object.pose_check"), nullptr);
  EXPECT_EQ(bb->snapshot()->History(c.object, "object.pose_check").back()->status,
            DescriptorStatus::kSuperseded);
}

// A touch that found nothing where the model has the object ("none where it says one") posts
// nothing, yet the data integration is offered and raises the doubt.
TEST(IntegrationTest, NoContactWhereTheModelHasTheObjectRaisesTheDoubt) {
  auto bb = OpenWithRules();
  Cell c = MakeObject(*bb, Vec3(0.1, 0.1, 0.015),
                      geometry::Box3(Vec3(0.08, 0.08, 0), Vec3(0.12, 0.12, 0.03)));
  {
    ActionId a = *bb->BeginAction({c.session, "range.surface_normal", "range", c.object});
    ActionBatch b;
    EntityRef surface = b.NewEntity(EntityKind::kSurface, c.object, "");
    b.PostDescriptor(surface, "surface.plane", *geometry::Plane::Create(Vec3::UnitZ(), 0.03));
    ASSERT_TRUE(bb->Commit(a, std::move(b)).ok());
  }
  const auto source = MakeIntegrationSource({});
  ASSERT_TRUE(IntegrateObject(*bb, c.session, c.object).ok());
  EXPECT_TRUE(source->Targets(*bb->snapshot()).empty());
  ActionId touch = *bb->BeginAction({c.session, "tactile.compliance", "tactile", c.object});
  ActionBatch failed;
  failed.Fail(FailureKind::kNoReading, "no contact: the pad found no top within 3 mm of the box's");
  ASSERT_TRUE(bb->Commit(touch, std::move(failed)).ok());
  ASSERT_EQ(source->Targets(*bb->snapshot()), std::vector<EntityId>{c.object});
  ASSERT_TRUE(IntegrateObject(*bb, c.session, c.object).ok());
  const Descriptor* doubt = bb->snapshot()->Current(c.object, "object.pose_doubt");
  ASSERT_NE(doubt, nullptr);
  const auto j = nlohmann::json::parse(std::get<JsonText>(doubt->value).text);
  EXPECT_EQ(j["detected"],
            "tactile.compliance found no contact: the pad found no top within 3 mm of the box's");
  EXPECT_EQ(j["contacts"], nlohmann::json::array({touch}));
}

TEST(IntegrationTest, NotAnObjectIsAnErrorAndStartsNoAction) {
  auto bb = OpenWithRules();
  Cell c = MakeObject(*bb, Vec3(0, 0, 0), geometry::Box3(Vec3(0, 0, 0), Vec3(1, 1, 1)));
  const size_t actions = bb->snapshot()->action_count();
  EXPECT_EQ(IntegrateObject(*bb, c.session, c.workspace).status().message(),
            "integration: entity 1 is not an object on the blackboard");
  EXPECT_EQ(IntegrateObject(*bb, c.session, 99).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(bb->snapshot()->action_count(), actions);
}

}  // namespace
}  // namespace aex::knowledge_sources::integration
