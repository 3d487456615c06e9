// The range knowledge sources on the simulated cell, through the blackboard, against the
// scenes' ground truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <tuple>

#include "drivers/sim/scene.h"
#include "geometry/angles.h"
#include "knowledge_sources/common/flange.h"
#include "knowledge_sources/integration/integrate.h"
#include "knowledge_sources/range/sources.h"
#include "knowledge_sources/range/surface_count.h"
#include "support/sim_cell.h"

namespace aex::knowledge_sources::range {
namespace {

using namespace aex::blackboard;
using aex::testing::SimCell;
using geometry::Box3;
using geometry::Plane;
using geometry::Vec3;

struct Sources : aex::testing::SourceList {
  Sources() : SourceList(AddRangeSources) {}
};

// Object `i` of the scene as vision would have found it: its 2-D box on the table and the
// box's centre.
EntityId PostSeenObject(SimCell& cell, int i) {
  const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell.scene.objects[i]);
  const Box3 b = truth.polyhedron.Bounds();
  const double table = cell.scene.workspace.min().z();
  return cell.PostObject(
      truth.id, Vec3(b.Center().x(), b.Center().y(), table),
      Box3(Vec3(b.min().x(), b.min().y(), table), Vec3(b.max().x(), b.max().y(), table)));
}

// What a line scan looking down along `axis` at `at` can tell apart, from the true shape:
// the faces the beam can measure (tilted less than its 70 deg grazing limit), and every run of
// faces it cannot (too steep, vertical, overhanging: a gap or a jump in height) as one. Rays
// 0.2 mm apart straight down give the true profile.
int TrueLineCount(const drivers::sim::World& world, int axis, double at, double from, double to) {
  const double table = world.table_z();
  std::vector<std::string> tokens;
  double last_z = table;
  for (double x = from; x <= to; x += 0.0002) {
    Vec3 origin(0, 0, 1.0);
    origin(axis) = x;
    origin(1 - axis) = at;
    const auto hit = world.Cast(geometry::Ray(origin, -Vec3::UnitZ()), 2.0);
    std::string token = "table";
    if (hit && hit->object >= 0) {
      if (hit->normal.z() > std::cos(geometry::Radians(70))) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.3f %.3f %.3f", hit->normal.x(), hit->normal.y(),
                      hit->normal.z());
        token = buf;
      } else {
        token = "steep";
      }
    }
    const double z = hit ? hit->point.z() : table;
    if (std::abs(z - last_z) > 0.002 && token != "steep" &&
        (tokens.empty() || tokens.back() != "steep")) {
      tokens.push_back("steep");  // a wall the rays cannot meet
    }
    last_z = z;
    if (tokens.empty() || tokens.back() != token) tokens.push_back(token);
  }
  return static_cast<int>(std::count_if(tokens.begin(), tokens.end(),
                                        [](const std::string& t) { return t != "table"; }));
}

// The true face plane nearest in angle to `p`.
double AngleToNearestFaceDeg(const geometry::Polyhedron& truth, const Plane& p) {
  double best = 180;
  for (const geometry::PolyFace& f : truth.faces)
    best = std::min(best, geometry::Degrees(p.AngleTo(truth.planes[f.plane])));
  return best;
}

class SurfaceCountOnScenes : public ::testing::TestWithParam<std::string> {};

TEST_P(SurfaceCountOnScenes, CountsPerLineAndTheEstimateMatchTheTruth) {
  auto cell = SimCell::FromSceneFile(GetParam());
  Sources ks;
  const EntityId o = PostSeenObject(*cell, 0);
  const SimCell::Outcome run = cell->RunOn(ks["range.surface_count"], o);
  ASSERT_FALSE(run.failed) << run.reason;
  EXPECT_GT(run.robot_time_s, 5.0);
  const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell->scene.objects[0]);
  Snapshot s = cell->snapshot();
  std::vector<int> truth_counts[2];
  int agree = 0, lines = 0;
  for (ObservationId id : s->ObservationsOf(run.action)) {
    const nlohmann::json meta = nlohmann::json::parse(s->observation(id)->meta_json);
    const int axis = meta["direction"] == "x" ? 0 : 1;
    for (size_t i = 0; i < meta["at_m"].size(); ++i) {
      const double margin = 0.006;
      const Box3 b = truth.polyhedron.Bounds();
      const int t = TrueLineCount(*cell->world, axis, meta["at_m"][i].get<double>(),
                                  b.min()(axis) - margin, b.max()(axis) + margin);
      truth_counts[axis].push_back(t);
      const int measured = meta["surfaces_per_line"][i].get<int>();
      // Lines over the object's fringe see too little to count (a sliver of top, fewer than
      // four readings, is no line) and do not vote; the rest must agree.
      if (measured == 0) continue;
      ++lines;
      agree += measured == t ? 1 : 0;
    }
  }
  ASSERT_GT(lines, 10);
  EXPECT_GE(agree * 10, lines * 9) << agree << " of " << lines << " lines agree with the truth";
  const double estimate = std::get<double>(s->Current(o, "object.surface_count")->value);
  EXPECT_EQ(estimate, EstimateSurfaceCount(truth_counts[0], truth_counts[1]));
  std::cout << GetParam() << ": surface count estimate " << estimate << " (true surfaces "
            << truth.surfaces << "); " << agree << " of " << lines << " lines right\n";

  // The 3-D box: from the table to the object's top, around the true extent.
  const Box3 box = std::get<Box3>(s->Current(o, "object.bbox")->value);
  const Box3 t = truth.polyhedron.Bounds();
  EXPECT_NEAR(box.max().z(), t.max().z(), 0.001);
  EXPECT_NEAR(box.min().z(), 0.0, 1e-9);
  EXPECT_LE(box.min().x(), t.min().x() + 0.001);
  EXPECT_GE(box.max().x(), t.max().x() - 0.001);

  // Surfaces found, each with points on one true face; then each surface's normal from three
  // points, within 0.5 deg of that face.
  const std::vector<EntityId> surfaces = s->Children(o, EntityKind::kSurface);
  ASSERT_GE(surfaces.size(), 1u);
  EXPECT_EQ(ks["range.surface_normal"].Targets(*s), surfaces);
  for (EntityId surface : surfaces) {
    const SimCell::Outcome n = cell->RunOn(ks["range.surface_normal"], surface);
    ASSERT_FALSE(n.failed) << n.reason;
    const Plane p = std::get<Plane>(cell->snapshot()->Current(surface, "surface.plane")->value);
    const double err = AngleToNearestFaceDeg(truth.polyhedron, p);
    EXPECT_LT(err, 0.5) << "surface " << surface;
    std::cout << "  surface " << surface << ": normal within " << err << " deg of the true face\n";
  }
  EXPECT_TRUE(ks["range.surface_normal"].Targets(*cell->snapshot()).empty());
  // Run again: what is already known is not found a second time.
  ActionId again = *cell->bb->BeginAction({cell->session, "range.surface_count", "range", o});
  ActionBatch batch;
  ks["range.surface_count"].Run(o, *cell->snapshot(), cell->devices, &batch);
  for (const auto& e : batch.entities()) EXPECT_NE(e.kind, EntityKind::kSurface);
  ASSERT_TRUE(cell->bb->Commit(again, std::move(batch)).ok());
}

INSTANTIATE_TEST_SUITE_P(Scenes, SurfaceCountOnScenes,
                         ::testing::Values("experiment-1.json", "experiment-2.json"));

TEST(SurfaceTypeTest, APlanarBlockAndACurvedHalfCylinder) {
  // Scene 1's block is planar; a half-cylinder of twelve facets lying on the table is curved.
  auto cell = SimCell::FromSceneFile("experiment-1.json");
  Sources ks;
  const EntityId block = PostSeenObject(*cell, 0);
  const SimCell::Outcome r = cell->RunOn(ks["range.surface_type"], block);
  ASSERT_FALSE(r.failed) << r.reason;
  EXPECT_EQ(std::get<std::string>(cell->snapshot()->Current(block, "object.surface_type")->value),
            "planar");

  nlohmann::json vertices = nlohmann::json::array();
  for (int i = 0; i <= 12; ++i) {
    const double a = M_PI * i / 12;
    for (double y : {0.0, 0.04}) vertices.push_back({0.025 * std::cos(a), y, 0.025 * std::sin(a)});
  }
  const nlohmann::json scene = {
      {"format", "aex-scene/1"},
      {"name", "arch"},
      {"workspace", {{"min", {0, 0, 0}}, {"max", {0.305, 0.305, 0.2}}}},
      {"objects",
       {{{"id", "arch"},
         {"shape", {{"type", "convex"}, {"vertices", vertices}}},
         {"pose", {{"position", {0.15, 0.13, 0}}, {"rpy_deg", {0, 0, 0}}}}}}}};
  SimCell arch(scene.dump(), "arch");
  const EntityId half_cylinder = PostSeenObject(arch, 0);
  const SimCell::Outcome c = arch.RunOn(ks["range.surface_type"], half_cylinder);
  ASSERT_FALSE(c.failed) << c.reason;
  EXPECT_EQ(
      std::get<std::string>(arch.snapshot()->Current(half_cylinder, "object.surface_type")->value),
      "curved");
}

// The true face `p` lies on: within 1 deg, and within 1 mm at the face's centre (printed);
// -1 for none.
int MatchingFace(const geometry::Polyhedron& truth, const Plane& p) {
  for (const geometry::PolyFace& f : truth.faces) {
    const Plane& q = truth.planes[f.plane];
    Vec3 centre = Vec3::Zero();
    for (int v : f.loop) centre += truth.vertices[v] / static_cast<double>(f.loop.size());
    if (geometry::Degrees(p.AngleTo(q)) < 1.0 && std::abs(p.SignedDistance(centre)) < 0.001) {
      std::printf("  face %d: %.2f deg, %.2f mm\n", f.plane, geometry::Degrees(p.AngleTo(q)),
                  p.SignedDistance(centre) * 1000);
      return f.plane;
    }
  }
  return -1;
}

TEST(SideSurfacesTest, TheFacesUnderTheOutlineOfScene6sBlocksAreMeasuredAndTheBaseIsTheTable) {
  auto cell = SimCell::FromSceneFile("experiment-6.json");
  Sources ks;
  for (int i : {0, 1}) {  // block_a, turned 20 deg, and block_b
    const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell->scene.objects[i]);
    const EntityId o = PostSeenObject(*cell, i);
    ASSERT_FALSE(cell->RunOn(ks["range.surface_count"], o).failed);
    for (EntityId s : ks["range.surface_normal"].Targets(*cell->snapshot())) {
      ASSERT_FALSE(cell->RunOn(ks["range.surface_normal"], s).failed);
    }
    std::vector<EntityId> targets = ks["range.side_surfaces"].Targets(*cell->snapshot());
    ASSERT_EQ(std::count(targets.begin(), targets.end(), o), 1) << truth.id;
    const SimCell::Outcome r = cell->RunOn(ks["range.side_surfaces"], o);
    ASSERT_FALSE(r.failed) << r.reason;
    Snapshot s = cell->snapshot();
    const nlohmann::json outline =
        nlohmann::json::parse(std::get<JsonText>(s->Current(o, "object.outline")->value).text);
    EXPECT_EQ(outline["sides_measured"], 4) << outline.dump();
    // Every plane on a distinct true face, within 1 deg and 1 mm: the top, the four sides, the
    // base.
    std::set<int> faces;
    for (EntityId surface : s->Children(o, EntityKind::kSurface)) {
      const Plane p = std::get<Plane>(s->Current(surface, "surface.plane")->value);
      const int face = MatchingFace(truth.polyhedron, p);
      EXPECT_GE(face, 0) << truth.id << " surface " << surface << " (" << s->entity(surface)->label
                         << ", offset " << p.offset()
                         << "): " << AngleToNearestFaceDeg(truth.polyhedron, p)
                         << " deg from the nearest face";
      faces.insert(face);
    }
    EXPECT_EQ(faces.size(), 6u) << truth.id;
    targets = ks["range.side_surfaces"].Targets(*s);
    EXPECT_EQ(std::count(targets.begin(), targets.end(), o), 0);
  }
  // A thin object's sides are too low to aim at: the key is no target.
  const EntityId key = PostSeenObject(*cell, 3);
  ASSERT_FALSE(cell->RunOn(ks["range.surface_count"], key).failed);
  for (EntityId s : ks["range.surface_normal"].Targets(*cell->snapshot()))
    cell->RunOn(ks["range.surface_normal"], s);
  const std::vector<EntityId> targets = ks["range.side_surfaces"].Targets(*cell->snapshot());
  EXPECT_EQ(std::count(targets.begin(), targets.end(), key), 0);
}

TEST(VerifySurfaceTest, AHypothesisCloseToTheFaceIsVerifiedAWrongOneCorrected) {
  auto cell = SimCell::FromSceneFile("experiment-1.json");
  Sources ks;
  const EntityId o = PostSeenObject(*cell, 0);
  const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell->scene.objects[0]);
  // The block's top (the face with the most upward normal), as touch might hypothesise it:
  // tilted by 1.5 deg, then by 10 deg.
  const Plane* top = &truth.polyhedron.planes[0];
  for (const Plane& p : truth.polyhedron.planes) {
    if (p.normal().z() > top->normal().z()) top = &p;
  }
  for (double tilt_deg : {1.5, 10.0}) {
    const Eigen::AngleAxisd turn(geometry::Radians(tilt_deg), Vec3::UnitX());
    const Vec3 through = top->Project(truth.centroid);
    const Plane hyp = *Plane::FromPointNormal(through, turn * top->normal());
    ActionId a = *cell->bb->BeginAction({cell->session, "tactile.trace_edges", "tactile", o});
    ActionBatch batch;
    EntityRef s = batch.NewEntity(EntityKind::kSurface, o, "hyp");
    batch.PostDescriptor(s, "surface.plane", hyp);
    batch.PostDescriptor(s, "surface.adjacent", std::vector<EntityId>{});
    const EntityId surface = cell->bb->Commit(a, std::move(batch))->entities[0];
    ASSERT_EQ(ks["range.verify_surface"].Targets(*cell->snapshot()),
              std::vector<EntityId>{surface});

    const SimCell::Outcome v = cell->RunOn(ks["range.verify_surface"], surface);
    ASSERT_FALSE(v.failed) << v.reason;
    Snapshot snap = cell->snapshot();
    const Descriptor* plane = snap->Current(surface, "surface.plane");
    EXPECT_EQ(plane->status, DescriptorStatus::kVerified);
    // Five points on a patch 6-13 mm across: within 1 deg (the normal knowledge source, with
    // its larger patches, is held to 0.5 deg above).
    const double err = geometry::Degrees(std::get<Plane>(plane->value).AngleTo(*top));
    EXPECT_LT(err, 1.0);
    std::cout << "hypothesis tilted " << tilt_deg << " deg: the checked plane is " << err
              << " deg from the top\n";
    std::string verdict;
    for (ObservationId id : snap->ObservationsOf(v.action)) {
      if (snap->observation(id)->kind == "verification") {
        verdict = nlohmann::json::parse(snap->observation(id)->meta_json)["verdict"];
      }
    }
    EXPECT_EQ(verdict, tilt_deg < 3 ? "verified" : "corrected");
    // The adjacency is verified with a plane that was right, left as it was with one that was not.
    EXPECT_EQ(snap->Current(surface, "surface.adjacent")->status,
              tilt_deg < 3 ? DescriptorStatus::kVerified : DescriptorStatus::kHypothesized);
    EXPECT_TRUE(ks["range.verify_surface"].Targets(*snap).empty());
  }
}

// The plane of the true object that every point lies on (within 1 mm), or -1.
int TrueFaceOf(const drivers::sim::TruthObject& truth, const std::vector<Vec3>& points) {
  for (size_t p = 0; p < truth.polyhedron.planes.size(); ++p) {
    const auto on = [&](const Vec3& q) {
      return std::abs(truth.polyhedron.planes[p].SignedDistance(q)) < 0.001;
    };
    if (std::all_of(points.begin(), points.end(), on)) return static_cast<int>(p);
  }
  return -1;
}

TEST(SegmentImageTest, TheHousesRoofIsTwoSurfacesOnItsTwoSlopes) {
  auto cell = SimCell::FromSceneFile("experiment-2.json");
  Sources ks;
  const EntityId o = PostSeenObject(*cell, 0);
  ASSERT_EQ(ks["range.segment_image"].Targets(*cell->snapshot()), std::vector<EntityId>{o});
  const SimCell::Outcome r = cell->RunOn(ks["range.segment_image"], o);
  ASSERT_FALSE(r.failed) << r.reason;
  const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell->scene.objects[0]);
  Snapshot s = cell->snapshot();
  const std::vector<EntityId> surfaces = s->Children(o, EntityKind::kSurface);
  ASSERT_EQ(surfaces.size(), 2u);
  std::set<int> faces;
  for (EntityId surface : surfaces) {
    const auto& points = std::get<std::vector<Vec3>>(s->Current(surface, "surface.points")->value);
    ASSERT_GE(points.size(), 20u);
    // Every point on one roof face (within 1 mm).
    const int face = TrueFaceOf(truth, points);
    EXPECT_GE(face, 0);
    EXPECT_GT(truth.polyhedron.planes[face].normal().z(), 0.5);
    EXPECT_LT(truth.polyhedron.planes[face].normal().z(), 0.99);
    faces.insert(face);
  }
  EXPECT_EQ(faces.size(), 2u);
  EXPECT_TRUE(ks["range.segment_image"].Targets(*s).empty());
}

// A scene's plane [nx, ny, nz, d] with its normal `tilt_deg` from the vertical, turned
// `azimuth_deg` about it.
std::string PlaneText(double tilt_deg, double azimuth_deg, double d) {
  const double t = geometry::Radians(tilt_deg), a = geometry::Radians(azimuth_deg);
  return "[" + std::to_string(std::sin(t) * std::cos(a)) + ", " +
         std::to_string(std::sin(t) * std::sin(a)) + ", " + std::to_string(std::cos(t)) + ", " +
         std::to_string(d) + "]";
}

// A block with a level top and three faces sloping 30, 40 and 50 degrees (cut off its top
// edges): the range image gives each up-facing face a surface of its own, every point on it
// (within 1 mm: the laser's mount is calibrated to 0.3 mm and 0.5 degrees).
TEST(SegmentImageTest, ATopWithThreeSlopesIsFourSurfaces) {
  SimCell cell(R"({"format": "aex-scene/1", "name": "slopes",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [{"id": "gem", "shape": {"type": "halfspaces", "planes": [
      [1, 0, 0, 0.03], [-1, 0, 0, 0.03], [0, 1, 0, 0.03], [0, -1, 0, 0.03], [0, 0, 1, 0.04],
      [0, 0, -1, 0], )" +
                   PlaneText(30, 0, 0.045) + ", " + PlaneText(40, 120, 0.045) + ", " +
                   PlaneText(50, 240, 0.04) + R"(]},
      "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, 0]}}]})",
               "slopes");
  Sources ks;
  const EntityId o = PostSeenObject(cell, 0);
  const SimCell::Outcome r = cell.RunOn(ks["range.segment_image"], o);
  ASSERT_FALSE(r.failed) << r.reason;
  const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell.scene.objects[0]);
  Snapshot s = cell.snapshot();
  std::set<int> faces;
  for (EntityId surface : s->Children(o, EntityKind::kSurface)) {
    const auto& points = std::get<std::vector<Vec3>>(s->Current(surface, "surface.points")->value);
    const int face = TrueFaceOf(truth, points);
    EXPECT_GE(face, 0) << "a surface's points are not all on one face";
    faces.insert(face);
  }
  EXPECT_EQ(faces.size(), 4u);
  EXPECT_EQ(s->Children(o, EntityKind::kSurface).size(), 4u);
}

// The coarse scans of object `o`, then the views of what the model has not measured or
// verified (each followed by the data integration) until none is left or `limit` were taken;
// returns how many were.
int ScanAndViewUntilDone(SimCell& cell, EntityId o, int limit) {
  Sources ks;
  EXPECT_FALSE(cell.RunOn(ks["range.surface_count"], o).failed);
  EXPECT_TRUE(integration::IntegrateObject(*cell.bb, cell.session, o).ok());
  int views = 0;
  for (; views < limit && !ks["range.view_faces"].Targets(*cell.snapshot()).empty(); ++views) {
    const SimCell::Outcome r = cell.RunOn(ks["range.view_faces"], o);
    EXPECT_FALSE(r.failed) << r.reason;
    EXPECT_TRUE(integration::IntegrateObject(*cell.bb, cell.session, o).ok());
  }
  return views;
}

// A block with a face sloping 35 degrees, one undercut 20 degrees below the horizon and one
// turned 30 degrees about the vertical: after the coarse scans, the views of what the model
// has not measured or verified go on (each followed by the data integration) until none is
// left, and then every face but the base has a surface with a verified plane within 1 degree
// of it; nothing the views measured lies off the object's faces.
TEST(ViewFacesTest, EveryFaceOfASlopedAndUndercutBlockIsMeasuredAndVerified) {
  SimCell cell(R"({"format": "aex-scene/1", "name": "views",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [{"id": "gem", "shape": {"type": "halfspaces", "planes": [
      [-1, 0, 0, 0.03], [0, -1, 0, 0.03], [0, 0, 1, 0.04], [0, 0, -1, 0], )" +
                   PlaneText(55, 0, 0.03) + ", " + PlaneText(110, 90, 0.028) + ", " +
                   PlaneText(90, 210, 0.032) + R"(]},
      "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, 0]}}]})",
               "views");
  const EntityId o = PostSeenObject(cell, 0);
  const int views = ScanAndViewUntilDone(cell, o, 12);
  EXPECT_LT(views, 12) << "the views never ended";
  const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell.scene.objects[0]);
  Snapshot s = cell.snapshot();
  for (const Plane& face : truth.polyhedron.planes) {
    if (face.normal().z() < -0.99) continue;  // the base
    double best = 180;
    for (EntityId surface : s->Children(o, EntityKind::kSurface)) {
      const Descriptor* p = s->Current(surface, "surface.plane");
      if (p == nullptr || p->status != DescriptorStatus::kVerified) continue;
      best = std::min(best, geometry::Degrees(std::get<Plane>(p->value).AngleTo(face)));
    }
    EXPECT_LT(best, 1.0) << "face (" << face.normal().transpose() << ")";
  }
  const nlohmann::json record =
      nlohmann::json::parse(std::get<JsonText>(s->Current(o, "object.views")->value).text);
  EXPECT_EQ(static_cast<int>(record.size()), views);
  for (EntityId surface : s->Children(o, EntityKind::kSurface)) {
    const Descriptor* p = s->Current(surface, "surface.points");
    if (p == nullptr || p->provenance.knowledge_source != "range.view_faces") continue;
    EXPECT_GE(TrueFaceOf(truth, std::get<std::vector<Vec3>>(p->value)), 0);
  }
}

// A block with a face sloping 35 degrees: the coarse scans find its surfaces and the three-point
// patch measures both, the top and the slope (range.surface_normal: a small patch, its normal
// known to about a degree); then the views go on until none is left. A view that confirms a plane
// verifies it with what the two measurements tell together, weighted by their sigmas: the plane the
// patch knew least (the slope's, its patch seen at a steep incidence) is known with a sigma 30 %
// smaller or more (0.68 -> 0.38 deg), and each lies within 0.5 deg of its face (a view farther off
// replaces the patch's plane). Before, a confirmed plane was verified as the patch measured it,
// with the patch's sigmas (and two corners the views saw 10 mm apart merged into one).
TEST(ViewFacesTest, AConfirmedPlaneIsKnownAsWellAsBothMeasurementsTell) {
  SimCell cell(R"({"format": "aex-scene/1", "name": "confirm",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [{"id": "block", "shape": {"type": "halfspaces", "planes": [
      [1, 0, 0, 0.03], [-1, 0, 0, 0.03], [0, 1, 0, 0.025], [0, -1, 0, 0.025],
      [0, 0, 1, 0.04], [0, 0, -1, 0], )" +
                   PlaneText(55, 0, 0.03) + R"(]},
      "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, 20]}}]})",
               "confirm");
  const EntityId o = PostSeenObject(cell, 0);
  Sources ks;
  ASSERT_FALSE(cell.RunOn(ks["range.surface_count"], o).failed);
  std::map<EntityId, double> patch_sigma_deg;  // of each surface the patch measured
  for (EntityId surface : ks["range.surface_normal"].Targets(*cell.snapshot())) {
    if (cell.RunOn(ks["range.surface_normal"], surface).failed) continue;
    const Descriptor* p = cell.snapshot()->Current(surface, "surface.plane");
    ASSERT_NE(p, nullptr);
    patch_sigma_deg[surface] = geometry::Degrees(std::sqrt(p->uncertainty.covariance[0]));
  }
  ASSERT_EQ(patch_sigma_deg.size(), 2u);  // the top and the slope
  ASSERT_TRUE(integration::IntegrateObject(*cell.bb, cell.session, o).ok());
  for (int views = 0; views < 12 && !ks["range.view_faces"].Targets(*cell.snapshot()).empty();
       ++views) {
    ASSERT_FALSE(cell.RunOn(ks["range.view_faces"], o).failed);
    ASSERT_TRUE(integration::IntegrateObject(*cell.bb, cell.session, o).ok());
  }
  const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell.scene.objects[0]);
  Snapshot s = cell.snapshot();
  int confirmed = 0;
  double largest = 0;
  for (const auto& [surface, sigma_deg] : patch_sigma_deg) largest = std::max(largest, sigma_deg);
  for (const auto& [surface, sigma_deg] : patch_sigma_deg) {
    const Descriptor* p = s->Current(surface, "surface.plane");
    if (p == nullptr || p->status != DescriptorStatus::kVerified) continue;
    ++confirmed;
    const Plane& plane = std::get<Plane>(p->value);
    const double after_deg = geometry::Degrees(std::sqrt(p->uncertainty.covariance[0]));
    if (sigma_deg == largest) {
      EXPECT_LT(after_deg, 0.7 * sigma_deg) << "surface " << surface;
    }
    double best = 180;
    for (const Plane& face : truth.polyhedron.planes)
      best = std::min(best, geometry::Degrees(plane.AngleTo(face)));
    EXPECT_LT(best, 0.5) << "surface " << surface << " (" << plane.normal().transpose() << ")";
  }
  EXPECT_EQ(confirmed, 2);
}

// A block whose face on its -y side is undercut 28 degrees below the horizon and turned 35
// degrees about the vertical from the box's -y side: the view aimed along the box side meets it
// at 71 degrees, beyond the laser's limit; the looks turned 40 degrees to either side meet it at
// 63 and measure it: its plane within 1 degree.
TEST(ViewFacesTest, AnUndercutFaceTurnedFromTheBoxsAxesIsFoundByATurnedLook) {
  SimCell cell(R"({"format": "aex-scene/1", "name": "turned",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [{"id": "block", "shape": {"type": "halfspaces", "planes": [
      [1, 0, 0, 0.03], [-1, 0, 0, 0.03], [0, 1, 0, 0.03], [0, 0, 1, 0.04], [0, 0, -1, 0], )" +
                   PlaneText(118, 235, 0.024) + R"(]},
      "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, 0]}}]})",
               "turned");
  const EntityId o = PostSeenObject(cell, 0);
  ScanAndViewUntilDone(cell, o, 16);
  const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell.scene.objects[0]);
  const Plane undercut = truth.polyhedron.planes.back();
  ASSERT_LT(undercut.normal().z(), -0.4);
  Snapshot s = cell.snapshot();
  double best = 180;
  for (EntityId surface : s->Children(o, EntityKind::kSurface)) {
    const Descriptor* p = s->Current(surface, "surface.plane");
    if (p == nullptr) continue;
    best = std::min(best, geometry::Degrees(std::get<Plane>(p->value).AngleTo(undercut)));
  }
  EXPECT_LT(best, 1.0);
  bool turned = false;
  for (const auto& w :
       nlohmann::json::parse(std::get<JsonText>(s->Current(o, "object.views")->value).text))
    turned = turned || w.contains("turn_deg");
  EXPECT_TRUE(turned);
}

// A low block with a wall 65 mm in front of its -y side, 100 mm taller than the block: the look
// along that side's normal would put the tool into the wall. The look goes on in the next
// direction that gets there (turned, or tilted less), and the side is measured: its plane
// verified within 1 degree.
TEST(ViewFacesTest, ALookAWallBlocksGoesOnInAnotherDirection) {
  SimCell scene(R"({"format": "aex-scene/1", "name": "blocked",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [
      {"id": "block", "shape": {"type": "box", "size": [0.04, 0.04, 0.02]},
       "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, 0]}},
      {"id": "wall", "shape": {"type": "box", "size": [0.14, 0.02, 0.12]},
       "pose": {"position": [0.15, 0.055, 0], "rpy_deg": [0, 0, 0]}}]})",
                "blocked");
  const EntityId o = PostSeenObject(scene, 0);
  ScanAndViewUntilDone(scene, o, 16);
  Snapshot s = scene.snapshot();
  const Plane side = *Plane::Create(-Vec3::UnitY(), -0.13);
  double best = 180;
  for (EntityId surface : s->Children(o, EntityKind::kSurface)) {
    const Descriptor* p = s->Current(surface, "surface.plane");
    if (p == nullptr || p->status != DescriptorStatus::kVerified) continue;
    best = std::min(best, geometry::Degrees(std::get<Plane>(p->value).AngleTo(side)));
  }
  EXPECT_LT(best, 1.0);
  int blocked = 0;
  for (const auto& w :
       nlohmann::json::parse(std::get<JsonText>(s->Current(o, "object.views")->value).text)) {
    blocked += w.value("blocked_directions", 0);
  }
  EXPECT_GT(blocked, 0);
}

// A T 22 mm high whose stem is wide and short (57 by 16 mm, under a bar 94 by 24 mm): the
// coarse scans and the first views give the box's planes, the stem's end among them. The
// views aimed at the -y side also read the bar's underside beside the stem, 16 mm in, inside
// the box's model and parallel to its side: a face of the object (not another's), measured
// within 1 degree and 1 mm, and the model, integrated, is concave.
TEST(ViewFacesTest, AFaceInsideTheModelParallelToItsSideIsTheObjectsOwn) {
  SimCell cell(R"({"format": "aex-scene/1", "name": "tee",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [{"id": "tee", "shape": {"type": "prism", "height": 0.022, "polygon": [
      [-0.027, -0.018], [0.030, -0.018], [0.030, -0.002], [0.046, -0.002], [0.046, 0.022],
      [-0.049, 0.022], [-0.049, -0.002], [-0.027, -0.002]]},
      "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, 0]}}]})",
               "tee");
  const EntityId o = PostSeenObject(cell, 0);
  ScanAndViewUntilDone(cell, o, 16);
  Snapshot s = cell.snapshot();
  const Plane underside = *Plane::Create(-Vec3::UnitY(), -0.148);
  bool found = false;
  for (EntityId surface : s->Children(o, EntityKind::kSurface)) {
    const Descriptor* p = s->Current(surface, "surface.plane");
    if (p == nullptr) continue;
    const Plane& plane = std::get<Plane>(p->value);
    found = found || (geometry::Degrees(plane.AngleTo(underside)) < 1.0 &&
                      std::abs(plane.offset() - underside.offset()) < 0.001);
  }
  EXPECT_TRUE(found) << "the bar's underside was not measured";
  ASSERT_NE(s->Current(o, "object.category"), nullptr);
  EXPECT_EQ(std::get<std::string>(s->Current(o, "object.category")->value), "concave");
}

// A low L (25 mm) and a tall block (70 mm) turned 45 deg, 12 mm apart, their boxes in plan
// overlapping; the block's coarse scans came first. The L's views read the block's sides inside
// both boxes; those readings lie nearer the block's measured points, so no surface of the L
// has them (the L is concave: no face of it need bound the others): every surface its views
// measured lies on a face of the L (within 3 deg and 3 mm; the block's sides facing it are
// parallel to the L's and 12 mm away).
TEST(ViewFacesTest, WhereTwoBoxesOverlapAReadingIsTheObjectsWhosePointsLieNearer) {
  SimCell cell(R"({"format": "aex-scene/1", "name": "overlap",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [
      {"id": "low", "shape": {"type": "prism", "height": 0.025, "polygon": [[-0.025, -0.015],
        [0.025, -0.015], [0.025, 0.0], [0.0, 0.0], [0.0, 0.015], [-0.025, 0.015]]},
       "pose": {"position": [0.13, 0.13, 0], "rpy_deg": [0, 0, 45]}},
      {"id": "tall", "shape": {"type": "box", "size": [0.05, 0.03, 0.07]},
       "pose": {"position": [0.1091, 0.1685, 0], "rpy_deg": [0, 0, 45]}}]})",
               "overlap");
  Sources ks;
  const EntityId low = PostSeenObject(cell, 0);
  const EntityId tall = PostSeenObject(cell, 1);
  ASSERT_FALSE(cell.RunOn(ks["range.surface_count"], tall).failed);
  ASSERT_TRUE(integration::IntegrateObject(*cell.bb, cell.session, tall).ok());
  ASSERT_FALSE(cell.RunOn(ks["range.surface_count"], low).failed);
  ASSERT_TRUE(integration::IntegrateObject(*cell.bb, cell.session, low).ok());
  for (int views = 0; views < 16; ++views) {
    const std::vector<EntityId> targets = ks["range.view_faces"].Targets(*cell.snapshot());
    if (std::find(targets.begin(), targets.end(), low) == targets.end()) break;
    const SimCell::Outcome r = cell.RunOn(ks["range.view_faces"], low);
    ASSERT_FALSE(r.failed) << r.reason;
    ASSERT_TRUE(integration::IntegrateObject(*cell.bb, cell.session, low).ok());
  }
  const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell.scene.objects[0]);
  Snapshot s = cell.snapshot();
  int viewed = 0;
  for (EntityId surface : s->Children(low, EntityKind::kSurface)) {
    const Descriptor* p = s->Current(surface, "surface.points");
    if (p == nullptr || p->provenance.knowledge_source != "range.view_faces") continue;
    ++viewed;
    const Plane& plane = std::get<Plane>(s->Current(surface, "surface.plane")->value);
    bool on_the_l = false;
    for (const Plane& face : truth.polyhedron.planes) {
      on_the_l = on_the_l || (geometry::Degrees(plane.AngleTo(face)) < 3 &&
                              std::abs(plane.offset() - face.offset()) < 0.003);
    }
    EXPECT_TRUE(on_the_l) << "surface " << surface << " (" << plane.normal().transpose() << ", "
                          << plane.offset() << ") is no face of the L";
  }
  EXPECT_GT(viewed, 0);
}

// A block 110 mm tall, beyond the 70 mm the first window reads down to the table: the coarse
// scans read its top from higher up, so its box reaches the top (within 1 mm), not 70 mm.
TEST(SurfaceCountTest, ATallObjectsTopIsReadFromHigherUp) {
  SimCell cell(R"({"format": "aex-scene/1", "name": "tower",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [{"id": "tower", "shape": {"type": "box", "size": [0.04, 0.04, 0.11]},
      "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, 0]}}]})",
               "tower");
  Sources ks;
  const EntityId o = PostSeenObject(cell, 0);
  ASSERT_FALSE(cell.RunOn(ks["range.surface_count"], o).failed);
  const Box3 box = std::get<Box3>(cell.snapshot()->Current(o, "object.bbox")->value);
  EXPECT_NEAR(box.max().z(), 0.11, 0.001);
}

// Two blocks 12 mm apart that the camera saw as one object: the coarse scans find the table
// between them, so the object keeps one block (its box shrinks to it) and the other is a new
// object at that block's centre; neither has surfaces yet (each is scanned again in its box).
// A scene of two blocks 30 mm high on the line y = 0.15: "a" at x = 0.12, "b" at `b_x`, with
// their sizes in plan.
std::string TwoBlocks(const char* name, double a_size, double b_x, double b_sx, double b_sy) {
  const auto block = [](const char* id, double x, double sx, double sy) {
    return nlohmann::json{{"id", id},
                          {"shape", {{"type", "box"}, {"size", {sx, sy, 0.03}}}},
                          {"pose", {{"position", {x, 0.15, 0}}, {"rpy_deg", {0, 0, 0}}}}};
  };
  return nlohmann::json{
      {"format", "aex-scene/1"},
      {"name", name},
      {"workspace", {{"min", {0, 0, 0}}, {"max", {0.305, 0.305, 0.2}}}},
      {"objects", {block("a", 0.12, a_size, a_size), block("b", b_x, b_sx, b_sy)}}}
      .dump();
}

TEST(SurfaceCountTest, TwoBlocksTheCameraSawAsOneAreTwoObjects) {
  SimCell cell(TwoBlocks("pair", 0.03, 0.162, 0.03, 0.03), "pair");
  Sources ks;
  const EntityId o = cell.PostObject("ab", Vec3(0.141, 0.15, 0),
                                     Box3(Vec3(0.105, 0.135, 0), Vec3(0.177, 0.165, 0)));
  ASSERT_FALSE(cell.RunOn(ks["range.surface_count"], o).failed);
  Snapshot s = cell.snapshot();
  const std::vector<EntityId> objects = s->EntitiesOfKind(EntityKind::kObject);
  ASSERT_EQ(objects.size(), 2u);
  const Box3 kept = std::get<Box3>(s->Current(o, "object.bbox")->value);
  EXPECT_LT(kept.Size().x(), 0.04);
  const EntityId other = objects[0] == o ? objects[1] : objects[0];
  const Vec3 at = std::get<Vec3>(s->Current(other, "object.position")->value);
  const double expected_x = kept.Center().x() < 0.141 ? 0.162 : 0.12;
  EXPECT_NEAR(at.x(), expected_x, 0.003);
  EXPECT_NEAR(at.y(), 0.15, 0.003);
  EXPECT_TRUE(s->Children(o, EntityKind::kSurface).empty());
  EXPECT_EQ(s->Current(o, "object.surface_count"), nullptr);
}

// The measured points of the object's surfaces, all together.
std::vector<Vec3> SurfacePoints(const Snapshot& s, EntityId object) {
  std::vector<Vec3> out;
  for (EntityId surface : s->Children(object, EntityKind::kSurface)) {
    const auto& points = std::get<std::vector<Vec3>>(s->Current(surface, "surface.points")->value);
    out.insert(out.end(), points.begin(), points.end());
  }
  return out;
}

// range.surface_count run on the object until it counts (three times at most: its scans may
// first join another of the camera's objects to it or grow its box); then the measured points
// of its surfaces. Fails the test where an action fails or nothing is counted.
std::vector<Vec3> CountedSurfacePoints(SimCell& cell, EntityId object) {
  Sources ks;
  for (int k = 0; k < 3 && cell.snapshot()->Current(object, "object.surface_count") == nullptr &&
                  cell.snapshot()->Current(object, "object.bbox") != nullptr;
       ++k) {
    EXPECT_FALSE(cell.RunOn(ks["range.surface_count"], object).failed);
  }
  Snapshot s = cell.snapshot();
  EXPECT_NE(s->Current(object, "object.surface_count"), nullptr);
  return SurfacePoints(s, object);
}

// Two blocks of one height 8 mm apart, the camera's box 6 mm wider than the first: the coarse
// scans reach 6 mm beyond that, 4 mm over the second's edge, too little to be an object of its
// own. None of those readings becomes part of the first's surfaces (its top grouped with the
// second's, in one plane, would reach over the gap): every point of its surfaces lies on it.
TEST(SurfaceCountTest, ANeighboursEdgeInTheScansMarginIsNoPartOfTheObjectsSurfaces) {
  SimCell cell(TwoBlocks("close", 0.04, 0.168, 0.04, 0.02), "close");
  Sources ks;
  // The camera's box 6 mm wider than the block all round (its silhouette's shadow).
  const EntityId o =
      cell.PostObject("a", Vec3(0.12, 0.15, 0), Box3(Vec3(0.094, 0.124, 0), Vec3(0.146, 0.176, 0)));
  ASSERT_FALSE(cell.RunOn(ks["range.surface_count"], o).failed);
  Snapshot s = cell.snapshot();
  EXPECT_EQ(s->EntitiesOfKind(EntityKind::kObject).size(), 1u);
  const std::vector<Vec3> points = SurfacePoints(s, o);
  for (const Vec3& p : points) EXPECT_LT(p.x(), 0.1405) << "a point on the neighbour";
  EXPECT_GT(points.size(), 100u);
}

// A scene of blocks on the line y = 0.15, each {id, x, size in x, size in y, height}.
std::string BlocksInARow(
    const char* name,
    const std::vector<std::tuple<const char*, double, double, double, double>>& blocks) {
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& [id, x, sx, sy, h] : blocks) {
    objects.push_back({{"id", id},
                       {"shape", {{"type", "box"}, {"size", {sx, sy, h}}}},
                       {"pose", {{"position", {x, 0.15, 0}}, {"rpy_deg", {0, 0, 0}}}}});
  }
  return nlohmann::json{{"format", "aex-scene/1"},
                        {"name", name},
                        {"workspace", {{"min", {0, 0, 0}}, {"max", {0.305, 0.305, 0.2}}}},
                        {"objects", objects}}
      .dump();
}

// A block 30 mm high (x 0.10 to 0.14) and a tower 90 mm high 8 mm beside it, the block's
// camera box 6 mm wider than it all round: the scans reach 4 mm over the tower's edge. Those
// readings are apart from the block (the table between), so they are no part of its box: its
// top stays at the block's 30 mm (within 1 mm), not the tower's 90, and its side short of the
// tower.
TEST(SurfaceCountTest, ANeighboursReadingsInTheScansMarginAreNoPartOfTheObjectsBox) {
  SimCell cell(BlocksInARow("margin", {{"block", 0.12, 0.04, 0.04, 0.03},
                                       {"tower", 0.163, 0.03, 0.03, 0.09}}),
               "margin");
  Sources ks;
  const EntityId o = cell.PostObject("block", Vec3(0.12, 0.15, 0),
                                     Box3(Vec3(0.094, 0.124, 0), Vec3(0.146, 0.176, 0)));
  ASSERT_FALSE(cell.RunOn(ks["range.surface_count"], o).failed);
  Snapshot s = cell.snapshot();
  ASSERT_NE(s->Current(o, "object.surface_count"), nullptr);
  const Box3 box = std::get<Box3>(s->Current(o, "object.bbox")->value);
  EXPECT_NEAR(box.max().z(), 0.03, 0.001);
  EXPECT_LT(box.max().x(), 0.1475);
}

// A tower 100 mm high (x 0.10 to 0.14) and a block 30 mm high 12 mm beside it, each seen by
// the camera: the tower's box 6 mm short toward the block (the near side of a tall top falls
// outside its silhouette), the block's 8 mm wide toward the tower, over the tower's edge. The
// tower's readings run on into the block's box; the scans of both boxes tell the two apart
// (of what they read in the block's box, little touches the tower), so the block keeps its own
// position and box, and the tower's box grows to its own side only.
TEST(SurfaceCountTest, ATowerWhoseCameraBoxFallsShortOfItIsNotMergedWithItsNeighbour) {
  SimCell cell(BlocksInARow("short", {{"tower", 0.12, 0.04, 0.04, 0.10},
                                      {"block", 0.167, 0.03, 0.03, 0.03}}),
               "short");
  Sources ks;
  const EntityId tower = cell.PostObject("tower", Vec3(0.117, 0.15, 0),
                                         Box3(Vec3(0.10, 0.13, 0), Vec3(0.134, 0.17, 0)), "vision");
  const EntityId block = cell.PostObject(
      "block", Vec3(0.16, 0.15, 0), Box3(Vec3(0.136, 0.135, 0), Vec3(0.182, 0.165, 0)), "vision");
  ASSERT_FALSE(cell.RunOn(ks["range.surface_count"], tower).failed);
  Snapshot s = cell.snapshot();
  ASSERT_NE(s->Current(block, "object.bbox"), nullptr) << "the block was merged into the tower";
  EXPECT_EQ(s->Current(block, "object.bbox")->provenance.sensor, "vision");
  ASSERT_NE(s->Current(tower, "object.surface_count"), nullptr);
  const Box3 box = std::get<Box3>(s->Current(tower, "object.bbox")->value);
  EXPECT_NEAR(box.max().x(), 0.14, 0.0025);
  EXPECT_NEAR(box.max().z(), 0.10, 0.001);
}

// A scene of boxes, each {id, x, y, yaw in deg, size in x, y and z}.
std::string BlocksAt(
    const char* name,
    const std::vector<std::tuple<const char*, double, double, double, double, double, double>>&
        blocks) {
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& [id, x, y, yaw, sx, sy, sz] : blocks) {
    objects.push_back({{"id", id},
                       {"shape", {{"type", "box"}, {"size", {sx, sy, sz}}}},
                       {"pose", {{"position", {x, y, 0}}, {"rpy_deg", {0, 0, yaw}}}}});
  }
  return nlohmann::json{{"format", "aex-scene/1"},
                        {"name", name},
                        {"workspace", {{"min", {0, 0, 0}}, {"max", {0.305, 0.305, 0.2}}}},
                        {"objects", objects}}
      .dump();
}

// The box range.surface_count leaves the object with; the count is posted with it.
Box3 BoxAfterTheCount(SimCell& cell, EntityId o) {
  Sources ks;
  EXPECT_FALSE(cell.RunOn(ks["range.surface_count"], o).failed);
  Snapshot s = cell.snapshot();
  EXPECT_NE(s->Current(o, "object.surface_count"), nullptr);
  return std::get<Box3>(s->Current(o, "object.bbox")->value);
}

// A tower 91 mm tall near the workspace's corner (x 0.008 to 0.068, y 0.207 to 0.239), its
// camera box as the camera saw it in random-convex-1070: its top, seen from above the middle
// of the cell, falls outward on the table, 21 mm short of the tower's +x side and 11 mm of its
// -y side. The scans' readings run on to their end on those two sides; the box grows that way
// and is scanned again until the readings end on the table, in the one action: the box posted
// holds the tower, within 2.5 mm of each side it was short of, and the count with it.
TEST(SurfaceCountTest, ATowerRunningOnBeyondItsCameraBoxGetsABoxThatHoldsIt) {
  SimCell cell(BlocksAt("corner-tower", {{"tower", 0.038, 0.223, 0, 0.06, 0.032, 0.091}}),
               "corner-tower");
  const Box3 box = BoxAfterTheCount(
      cell, cell.PostObject("tower", Vec3(0.024, 0.241, 0),
                            Box3(Vec3(0.0018, 0.218, 0), Vec3(0.0474, 0.263, 0)), "vision"));
  EXPECT_NEAR(box.max().x(), 0.068, 0.0025);
  EXPECT_NEAR(box.min().y(), 0.207, 0.0025);
  EXPECT_LT(box.min().x(), 0.0085);
  EXPECT_GT(box.max().y(), 0.2385);
  EXPECT_NEAR(box.max().z(), 0.091, 0.001);
}

// A tower 103 mm tall turned 242 deg near the cell's far corner, its camera box as the camera
// saw it in random-convex-1039: 25 mm beside the tower toward the corner, the scans' margin
// only grazing it (none of their readings on the tower lies in the box). The readings in the
// margin are the object's all the same: the box grows toward the tower until it holds it,
// within 2.5 mm of its near sides.
TEST(SurfaceCountTest, ATowerItsCameraBoxLiesNearlyBesideGetsABoxThatHoldsIt) {
  SimCell cell(
      BlocksAt("far-corner-tower", {{"tower", 0.265, 0.2447, 241.88, 0.0194, 0.0464, 0.103}}),
      "far-corner-tower");
  const Box3 truth = drivers::sim::GroundTruth(cell.scene.objects[0])->polyhedron.Bounds();
  const Box3 box = BoxAfterTheCount(
      cell, cell.PostObject("tower", Vec3(0.285, 0.281, 0),
                            Box3(Vec3(0.266, 0.2596, 0), Vec3(0.3033, 0.3017, 0)), "vision"));
  EXPECT_NEAR(box.min().x(), truth.min().x(), 0.0025);
  EXPECT_NEAR(box.min().y(), truth.min().y(), 0.0025);
  EXPECT_NEAR(box.max().z(), 0.103, 0.001);
}

// The two objects of random-convex-1002 that stand 12-17 mm apart: a tower 100 mm tall and a
// block 61 mm tall before it, each with the box the camera gave it (the tower's reaching down
// to y = 0.1897, the block's up to 0.1987), the tower's as high as its first scans measured it
// (they look down from higher up then). The tower's scans reach 6 mm beyond its box, onto
// the block's top; along the lines in y, the shade at the tower's foot leaves no table reading
// between the two, which joins them. Those readings lie beyond the tower's box, in the block's,
// apart from the tower's own: no surface of the tower holds any of them (y under 0.195).
TEST(SurfaceCountTest, ANeighboursReadingsJoinedAlongALineAreNoPartOfTheObjectsSurfaces) {
  SimCell cell(R"({"format": "aex-scene/1", "name": "shade",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [
      {"id": "block", "pose": {"position": [0.0726, 0.1313, 0.0], "rpy_deg": [0.0, 0.0, 39.65]},
       "shape": {"type": "halfspaces", "planes": [[1.0, 0.0, 0.0, 0.04292],
         [-1.0, 0.0, 0.0, 0.04292], [0.0, 1.0, 0.0, 0.04843], [0.0, -1.0, 0.0, 0.04843],
         [0.0, 0.0, 1.0, 0.06119], [0.0, 0.0, -1.0, 0.0], [0.45584, -0.29204, 0.84079, 0.07485],
         [-0.609, 0.49124, -0.62274, 0.02866], [0.845, 0.23483, -0.48045, 0.03501],
         [0.07327, 0.76688, 0.63759, 0.06639], [-0.78582, 0.41454, 0.45896, 0.05337],
         [-0.39158, -0.19991, 0.89817, 0.07093], [0.64943, -0.42828, -0.62835, 0.03888],
         [0.58538, 0.76763, -0.26092, 0.04516], [-0.56194, -0.76094, -0.32434, 0.05022]]}},
      {"id": "tower", "pose": {"position": [0.1036, 0.2411, 0.0], "rpy_deg": [0.0, 0.0, 82.9]},
       "shape": {"type": "halfspaces", "planes": [[1.0, 0.0, 0.0, 0.0343],
         [-1.0, 0.0, 0.0, 0.0343], [0.0, 1.0, 0.0, 0.03994], [0.0, -1.0, 0.0, 0.03994],
         [0.0, 0.0, 1.0, 0.0999], [0.0, 0.0, -1.0, 0.0], [-0.34828, 0.29473, 0.88985, 0.07966],
         [0.73844, 0.6354, -0.22576, 0.02402], [-0.86864, 0.20469, 0.45119, 0.05364],
         [-0.66483, -0.4943, -0.56006, 0.02416], [0.28877, -0.77006, 0.56888, 0.08985],
         [0.46109, 0.88649, 0.03912, 0.04285], [0.77217, 0.09732, -0.62792, 0.00701]]}}]})",
               "shade");
  cell.PostObject("block", Vec3(0.076, 0.128, 0),
                  Box3(Vec3(0.0161, 0.0576, 0), Vec3(0.1354, 0.1987, 0)), "vision");
  const EntityId tower =
      cell.PostObject("tower", Vec3(0.095, 0.246, 0),
                      Box3(Vec3(0.0418, 0.1897, 0), Vec3(0.1477, 0.3032, 0.0999)), "vision");
  const std::vector<Vec3> points = CountedSurfacePoints(cell, tower);
  for (const Vec3& p : points) EXPECT_GT(p.y(), 0.195) << "a point on the block";
  EXPECT_GT(points.size(), 100u);
}

// The notch and the U of random-concave-1054, 10 mm apart and more, with the camera's boxes as
// it saw them: the notch's overlapping the U's by 20 mm in x, and a third box on the notch's far
// end (its scans find it part of the notch and its box joins the notch's). The U, 46 mm tall,
// is counted first. The notch's scans, over the overlap, read the U's top there, joined to the
// notch's readings along lines whose readings at the notch's foot are lost in its shade; those
// lie in the box the U's scans measured, no higher than its top: no surface of the notch holds
// any of them (none under 60 mm: the notch's lowest face above the table, its groove's floor,
// is at 83 mm).
TEST(SurfaceCountTest, ANeighboursReadingsInItsMeasuredBoxAreNoPartOfTheObjectsSurfaces) {
  SimCell cell(R"({"format": "aex-scene/1", "name": "overlap",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [
      {"id": "notch", "pose": {"position": [0.12134, 0.17033, 0.0], "rpy_deg": [0, 0, 145.94]},
       "shape": {"type": "union", "parts": [
         {"type": "box", "size": [0.03599, 0.06882, 0.11399],
          "pose": {"position": [-0.02947, 0, 0], "rpy_deg": [0, 0, 0]}},
         {"type": "box", "size": [0.02295, 0.06882, 0.08309],
          "pose": {"position": [0, 0, 0], "rpy_deg": [0, 0, 0]}},
         {"type": "box", "size": [0.02869, 0.06882, 0.11399],
          "pose": {"position": [0.02582, 0, 0], "rpy_deg": [0, 0, 0]}}]}},
      {"id": "U", "pose": {"position": [0.21911, 0.1305, 0.0], "rpy_deg": [0, 0, 141.69]},
       "shape": {"type": "prism", "height": 0.04619, "polygon": [[-0.0349, -0.08025],
         [0.03773, -0.08025], [0.03773, 0.0346], [0.01361, 0.0346], [0.01361, 0.01105],
         [-0.01644, 0.01105], [-0.01644, 0.0346], [-0.0349, 0.0346]]}}]})",
               "overlap");
  Sources ks;
  const EntityId u =
      cell.PostObject("U", Vec3(0.2455, 0.1513, 0),
                      Box3(Vec3(0.1718, 0.0719, 0), Vec3(0.3031, 0.2233, 0)), "vision");
  const EntityId notch =
      cell.PostObject("notch", Vec3(0.1354, 0.1599, 0),
                      Box3(Vec3(0.0797, 0.1005, 0), Vec3(0.1916, 0.2171, 0)), "vision");
  cell.PostObject("end", Vec3(0.0821, 0.1957, 0),
                  Box3(Vec3(0.0398, 0.1452, 0), Vec3(0.1244, 0.2455, 0)), "vision");
  ASSERT_FALSE(cell.RunOn(ks["range.surface_count"], u).failed);
  const std::vector<Vec3> points = CountedSurfacePoints(cell, notch);
  for (const Vec3& p : points) EXPECT_GT(p.z(), 0.06) << "a point on the U";
  EXPECT_GT(points.size(), 100u);
}

// The step of random-concave-1010 and the wedge on a block 10 mm and more before it, each seen
// by the camera as two objects. The step's first scans join its two into one and its box grows
// over both (a rectangle whose corner holds the wedge's upper end). The wedge's
// readings there join the step's only along lines, over the shade at the step's foot; they lie
// in the wedge's box: no surface of the step holds any of them (none under 70 mm, the step's
// lower top at 74).
TEST(SurfaceCountTest, ANeighboursReadingsInABoxGrownOverThemAreNoPartOfTheObjectsSurfaces) {
  SimCell cell(R"({"format": "aex-scene/1", "name": "corner",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [
      {"id": "step", "pose": {"position": [0.20635, 0.16895, 0.0], "rpy_deg": [0, 0, 45.18]},
       "shape": {"type": "union", "parts": [
         {"type": "box", "size": [0.07055, 0.051, 0.07395],
          "pose": {"position": [-0.03528, 0, 0], "rpy_deg": [0, 0, 0]}},
         {"type": "box", "size": [0.02657, 0.051, 0.11679],
          "pose": {"position": [0.01329, 0, 0], "rpy_deg": [0, 0, 0]}}]}},
      {"id": "wedge", "pose": {"position": [0.2477, 0.08837, 0.0], "rpy_deg": [0, 0, 285.06]},
       "shape": {"type": "union", "parts": [
         {"type": "box", "size": [0.06272, 0.09028, 0.02756],
          "pose": {"position": [0, 0, 0], "rpy_deg": [0, 0, 0]}},
         {"type": "halfspaces", "planes": [[1, 0, 0, 0.03136], [-1, 0, 0, 0.01047],
           [0, 1, 0, 0.04514], [0, -1, 0, 0.04514], [0, 0, -1, -0.02556],
           [0.69913, 0, 0.71499, 0.04163]]}]}}]})",
               "corner");
  const EntityId step =
      cell.PostObject("step", Vec3(0.1865, 0.1339, 0),
                      Box3(Vec3(0.1349, 0.0884, 0), Vec3(0.2381, 0.1794, 0)), "vision");
  cell.PostObject("step", Vec3(0.2392, 0.1868, 0),
                  Box3(Vec3(0.2012, 0.1489, 0), Vec3(0.2772, 0.2248, 0)), "vision");
  cell.PostObject("wedge", Vec3(0.2482, 0.1038, 0),
                  Box3(Vec3(0.1987, 0.0804, 0), Vec3(0.2977, 0.1273, 0)), "vision");
  cell.PostObject("wedge", Vec3(0.2567, 0.0672, 0),
                  Box3(Vec3(0.2102, 0.0369, 0), Vec3(0.3032, 0.0975, 0)), "vision");
  const std::vector<Vec3> points = CountedSurfacePoints(cell, step);
  for (const Vec3& p : points) EXPECT_GT(p.z(), 0.07) << "a point on the wedge";
  EXPECT_GT(points.size(), 100u);
}

// One block (x 0.08 to 0.16) that the camera saw as two objects side by side, the first's box
// ending at `first_to` in x, the second's starting at `second_from`: the first's readings run on
// into the second's box or to near it, the scans of both find one object, and the second's
// position and box are rejected; the first's box grows over both, to be scanned again.
void ExpectTheCamerasTwoObjectsAreOne(double first_to, double second_from) {
  SimCell cell(BlocksInARow("split", {{"bar", 0.12, 0.08, 0.03, 0.04}}), "split");
  Sources ks;
  const EntityId first = cell.PostObject(
      "bar", Vec3(0.099, 0.15, 0), Box3(Vec3(0.08, 0.135, 0), Vec3(first_to, 0.165, 0)), "vision");
  const EntityId second =
      cell.PostObject("bar", Vec3(0.14, 0.15, 0),
                      Box3(Vec3(second_from, 0.135, 0), Vec3(0.16, 0.165, 0)), "vision");
  ASSERT_FALSE(cell.RunOn(ks["range.surface_count"], first).failed);
  Snapshot s = cell.snapshot();
  EXPECT_EQ(s->Current(second, "object.bbox"), nullptr);
  EXPECT_EQ(s->Current(second, "object.position"), nullptr);
  EXPECT_EQ(s->Current(first, "object.surface_count"), nullptr);  // scanned again first
  const Box3 box = std::get<Box3>(s->Current(first, "object.bbox")->value);
  EXPECT_NEAR(box.min().x(), 0.08, 0.001);
  EXPECT_NEAR(box.max().x(), 0.16, 0.001);
}

TEST(SurfaceCountTest, OneBlockTheCameraSawAsTwoObjectsIsOne) {
  ExpectTheCamerasTwoObjectsAreOne(0.118, 0.119);
}

// The camera's two boxes 7 mm apart (a strip of the block the camera lost): the first's scans,
// 6 mm beyond its box, end short of the second's, with the block going on to their end; it is
// one object all the same.
TEST(SurfaceCountTest, OneBlockTheCameraSawAsTwoObjectsAStripApartIsOne) {
  ExpectTheCamerasTwoObjectsAreOne(0.116, 0.123);
}

// The notch of random-concave-1026, 118 mm tall, near the cell's edge: the camera saw it as
// the object it is and once more as a second object, shifted outward, whose box overlaps the
// first's by 22 mm in x and holds a quarter of the notch. Once the first's scans measured the
// notch, the second's read nothing but what lies in the box they measured: the second is no
// object (its position and box rejected, with the reason); the first stands.
TEST(SurfaceCountTest, AnObjectWhoseScansReadOnlyAMeasuredNeighbourIsNoObject) {
  SimCell cell(R"({"format": "aex-scene/1", "name": "towers",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [
      {"id": "notch", "pose": {"position": [0.10355, 0.22357, 0.0], "rpy_deg": [0, 0, 161.35]},
       "shape": {"type": "union", "parts": [
         {"type": "box", "size": [0.02805, 0.08577, 0.1185],
          "pose": {"position": [-0.02155, 0, 0], "rpy_deg": [0, 0, 0]}},
         {"type": "box", "size": [0.01506, 0.08577, 0.07251],
          "pose": {"position": [0, 0, 0], "rpy_deg": [0, 0, 0]}},
         {"type": "box", "size": [0.0172, 0.08577, 0.1185],
          "pose": {"position": [0.01613, 0, 0], "rpy_deg": [0, 0, 0]}}]}}]})",
               "towers");
  Sources ks;
  const EntityId first =
      cell.PostObject("notch", Vec3(0.1089, 0.2404, 0),
                      Box3(Vec3(0.0675, 0.1774, 0), Vec3(0.1496, 0.3033, 0)), "vision");
  const EntityId second =
      cell.PostObject("notch", Vec3(0.0605, 0.2519, 0),
                      Box3(Vec3(0.0316, 0.1970, 0), Vec3(0.0900, 0.3032, 0)), "vision");
  ASSERT_FALSE(cell.RunOn(ks["range.surface_count"], first).failed);
  ASSERT_NE(cell.snapshot()->Current(first, "object.surface_count"), nullptr);
  ASSERT_FALSE(cell.RunOn(ks["range.surface_count"], second).failed);
  Snapshot s = cell.snapshot();
  EXPECT_EQ(s->Current(second, "object.bbox"), nullptr);
  EXPECT_EQ(s->Current(second, "object.position"), nullptr);
  EXPECT_EQ(s->Current(second, "object.surface_count"), nullptr);
  EXPECT_TRUE(s->Children(second, EntityKind::kSurface).empty());
  EXPECT_NE(s->Current(first, "object.bbox"), nullptr);
  EXPECT_NE(s->Current(first, "object.position"), nullptr);
}

// A block 60 x 60 x 40 mm turned 45 deg: the box its scans measured holds the table at its
// four corners. An object the camera saw in one of them, 20 x 20 mm, is scanned: the readings
// are the table's and, in the scans' margin, a few of the block's side, all in the box the
// block's scans measured, too few for a set of their own. With nothing standing there it is no
// object (its position and box rejected, with the reason). A block 14 mm square and 20 mm tall
// beside the turned block's corner, outside the box its scans measured, whose scans read a few
// of the turned block's readings as well, is an object, its top counted.
void ExpectTheObjectByTheMeasuredBlock(bool something_there) {
  std::string scene = R"({"format": "aex-scene/1", "name": "corner",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [
      {"id": "block", "pose": {"position": [0.15, 0.15, 0.0], "rpy_deg": [0, 0, 45]},
       "shape": {"type": "box", "size": [0.06, 0.06, 0.04]}})";
  if (something_there) {
    scene += R"(,
      {"id": "small", "pose": {"position": [0.092, 0.15, 0.0], "rpy_deg": [0, 0, 0]},
       "shape": {"type": "box", "size": [0.014, 0.014, 0.02]}})";
  }
  scene += "]}";
  SimCell cell(scene, "corner");
  Sources ks;
  const EntityId block = cell.PostObject(
      "block", Vec3(0.15, 0.15, 0), Box3(Vec3(0.107, 0.107, 0), Vec3(0.193, 0.193, 0)), "vision");
  const EntityId other =
      something_there
          ? cell.PostObject("small", Vec3(0.093, 0.15, 0),
                            Box3(Vec3(0.084, 0.142, 0), Vec3(0.104, 0.158, 0)), "vision")
          : cell.PostObject("nothing", Vec3(0.119, 0.119, 0),
                            Box3(Vec3(0.109, 0.109, 0), Vec3(0.129, 0.129, 0)), "vision");
  ASSERT_FALSE(cell.RunOn(ks["range.surface_count"], block).failed);
  ASSERT_NE(cell.snapshot()->Current(block, "object.surface_count"), nullptr);
  const SimCell::Outcome scanned = cell.RunOn(ks["range.surface_count"], other);
  EXPECT_FALSE(scanned.failed) << scanned.reason;
  Snapshot s = cell.snapshot();
  EXPECT_NE(s->Current(block, "object.bbox"), nullptr);
  EXPECT_NE(s->Current(block, "object.position"), nullptr);
  if (something_there) {
    ASSERT_NE(s->Current(other, "object.bbox"), nullptr);
    EXPECT_NEAR(std::get<Box3>(s->Current(other, "object.bbox")->value).max().z(), 0.02, 0.001);
    EXPECT_NE(s->Current(other, "object.surface_count"), nullptr);
    return;
  }
  EXPECT_EQ(s->Current(other, "object.bbox"), nullptr);
  EXPECT_EQ(s->Current(other, "object.position"), nullptr);
  EXPECT_EQ(s->Current(other, "object.surface_count"), nullptr);
  const std::vector<const blackboard::Descriptor*> was = s->History(other, "object.position");
  ASSERT_FALSE(was.empty());
  EXPECT_EQ(was.back()->status, blackboard::DescriptorStatus::kRejected);
  const std::vector<blackboard::StatusChange> why = s->StatusHistory(was.back()->id);
  ASSERT_FALSE(why.empty());
  EXPECT_NE(why.back().reason.find("only what object " + std::to_string(block) + "'s scans"),
            std::string::npos)
      << why.back().reason;
}

TEST(SurfaceCountTest, AnObjectInAMeasuredNeighboursCornerWhereTheTableIsIsNoObject) {
  ExpectTheObjectByTheMeasuredBlock(false);
}

TEST(SurfaceCountTest, ABlockBesideAMeasuredNeighbourWhoseScansReadItTooIsAnObject) {
  ExpectTheObjectByTheMeasuredBlock(true);
}

// The T and the step of random-concave-1025: the step, 17 mm wide, a post 111 mm tall at one end
// of a bar 16 mm tall, seen by the camera as two objects, which its scans join into one whose box
// holds a third of the T, measured first. The T's readings are the most in the step's box and
// lie in the box the T's scans measured; the step's own readings lie in no other's: the step is
// an object, counted, its surfaces its own.
TEST(SurfaceCountTest, AnObjectBesideAMeasuredNeighbourWhoseReadingsItsBoxHoldsStands) {
  SimCell cell(R"({"format": "aex-scene/1", "name": "post",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [
      {"id": "T", "pose": {"position": [0.13541, 0.16315, 0.0], "rpy_deg": [0, 0, 230.81]},
       "shape": {"type": "prism", "height": 0.05869, "polygon": [[-0.01666, -0.04097],
         [-0.00116, -0.04097], [-0.00116, 0.00655], [0.05252, 0.00655], [0.05252, 0.02786],
         [-0.03469, 0.02786], [-0.03469, 0.00655], [-0.01666, 0.00655]]}},
      {"id": "step", "pose": {"position": [0.18352, 0.14181, 0.0], "rpy_deg": [0, 0, 49.47]},
       "shape": {"type": "union", "parts": [
         {"type": "box", "size": [0.0925, 0.01693, 0.01622],
          "pose": {"position": [-0.04625, 0, 0], "rpy_deg": [0, 0, 0]}},
         {"type": "box", "size": [0.02563, 0.01693, 0.11132],
          "pose": {"position": [0.01282, 0, 0], "rpy_deg": [0, 0, 0]}}]}}]})",
               "post");
  Sources ks;
  const EntityId t =
      cell.PostObject("T", Vec3(0.138, 0.1549, 0),
                      Box3(Vec3(0.0983, 0.0958, 0), Vec3(0.1846, 0.2091, 0)), "vision");
  const EntityId step =
      cell.PostObject("step", Vec3(0.1479, 0.0944, 0),
                      Box3(Vec3(0.1172, 0.0618, 0), Vec3(0.1919, 0.1339, 0)), "vision");
  cell.PostObject("step", Vec3(0.2076, 0.15, 0),
                  Box3(Vec3(0.1872, 0.1296, 0), Vec3(0.2279, 0.1703, 0)), "vision");
  ASSERT_FALSE(cell.RunOn(ks["range.surface_count"], t).failed);
  // Its surfaces are the post's top (111 mm) and the bar's (16 mm), none the T's (59 mm).
  const std::vector<Vec3> points = CountedSurfacePoints(cell, step);
  Snapshot s = cell.snapshot();
  ASSERT_NE(s->Current(step, "object.bbox"), nullptr);
  EXPECT_NEAR(std::get<Box3>(s->Current(step, "object.bbox")->value).max().z(), 0.1113, 0.001);
  EXPECT_GT(points.size(), 20u);
  for (const Vec3& p : points) EXPECT_FALSE(p.z() > 0.03 && p.z() < 0.09) << "a point on the T";
}

// Whether a surface of `object` faces `normal` (in plan) within 1 deg and lies within 1 mm of
// (`at`, `z`).
bool HasSurfaceOn(const State& s, EntityId object, const geometry::Vec2& normal,
                  const geometry::Vec2& at, double z) {
  for (EntityId surface : s.Children(object, EntityKind::kSurface)) {
    const Descriptor* d = s.Current(surface, "surface.plane");
    if (d == nullptr) continue;  // the top's points, its patch over the channel
    const Plane& p = std::get<Plane>(d->value);
    if (p.normal().head<2>().dot(normal) > std::cos(geometry::Radians(1)) &&
        std::abs(p.SignedDistance(Vec3(at.x(), at.y(), z))) < 0.001)
      return true;
  }
  return false;
}

// A U 40 mm high, 60 x 50 mm, turned 20 deg, its channel 22 mm wide and 25 mm deep.
constexpr const char* kUScene = R"({"format": "aex-scene/1", "name": "u",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [{"id": "u", "shape": {"type": "prism", "height": 0.04, "polygon": [
      [-0.03, -0.025], [0.03, -0.025], [0.03, 0.025], [0.011, 0.025], [0.011, 0.0],
      [-0.011, 0.0], [-0.011, 0.025], [-0.03, 0.025]]},
      "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, 20]}}]})";

// A U 40 mm high whose channel is 22 mm wide: the walls inside its outline, which no side of
// the outline's hull stands under, are found from the scans' jumps in height and measured, each
// a surface within 1 deg and 1 mm of its face; the beam aimed at an arm's inner wall had to be
// tilted less than the 55 deg of the outer sides to pass over the other arm.
TEST(SideSurfacesTest, TheWallsOfAUsChannelAreMeasuredWithTheBeamPassingOverTheOtherArm) {
  SimCell cell(kUScene, "u");
  Sources ks;
  const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell.scene.objects[0]);
  const EntityId o = PostSeenObject(cell, 0);
  ASSERT_FALSE(cell.RunOn(ks["range.surface_count"], o).failed);
  for (EntityId s : ks["range.surface_normal"].Targets(*cell.snapshot()))
    cell.RunOn(ks["range.surface_normal"], s);  // the top's middle is over the channel
  const SimCell::Outcome r = cell.RunOn(ks["range.side_surfaces"], o);
  ASSERT_FALSE(r.failed) << r.reason;
  Snapshot s = cell.snapshot();
  const nlohmann::json outline =
      nlohmann::json::parse(std::get<JsonText>(s->Current(o, "object.outline")->value).text);
  // The channel's faces, each by its normal (into the channel) and its middle, in the U's frame
  // turned as the scene turns it.
  const Eigen::Rotation2Dd turn(geometry::Radians(20));
  const std::vector<std::pair<geometry::Vec2, geometry::Vec2>> channel = {
      {turn * geometry::Vec2(-1, 0), turn * geometry::Vec2(0.011, 0.0125)},
      {turn * geometry::Vec2(0, 1), turn * geometry::Vec2(0, 0)},
      {turn * geometry::Vec2(1, 0), turn * geometry::Vec2(-0.011, 0.0125)}};
  int measured = 0;
  for (const auto& [normal, middle] : channel) {
    const bool found = HasSurfaceOn(*s, o, normal, middle + geometry::Vec2(0.15, 0.15), 0.02);
    EXPECT_TRUE(found) << "the channel's face facing (" << normal.transpose() << ") "
                       << outline["walls"].dump();
    measured += found;
  }
  EXPECT_EQ(measured, 3);
  double least_tilt = 90;
  for (const nlohmann::json& w : outline["walls"]) {
    if (w.value("measured", false) && w.contains("tilt_deg"))
      least_tilt = std::min(least_tilt, w["tilt_deg"].get<double>());
  }
  EXPECT_LT(least_tilt, 50);
  EXPECT_GE(least_tilt, 28);
  // Every plane lies on a face of the U.
  for (EntityId surface : s->Children(o, EntityKind::kSurface)) {
    const Descriptor* d = s->Current(surface, "surface.plane");
    if (d == nullptr) continue;
    EXPECT_GE(MatchingFace(truth.polyhedron, std::get<Plane>(d->value)), 0)
        << "surface " << s->entity(surface)->label;
  }
}

// A tall U, 84 mm high, its channel 17 mm wide and 40 mm deep: a beam that meets an arm's inner
// wall within the incidence limit (tilted 28 deg or more) and passes over the other arm reaches
// only the wall's upper third. The walls are aimed at there and measured.
TEST(SideSurfacesTest, TheWallsOfADeepNarrowChannelAreMeasuredNearTheirTop) {
  SimCell cell(R"({"format": "aex-scene/1", "name": "tall-u",
      "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
      "objects": [{"id": "u", "shape": {"type": "prism", "height": 0.084, "polygon": [
        [-0.03, -0.03], [0.03, -0.03], [0.03, 0.03], [0.0085, 0.03], [0.0085, -0.01],
        [-0.0085, -0.01], [-0.0085, 0.03], [-0.03, 0.03]]},
        "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, -30]}}]})",
               "tall-u");
  Sources ks;
  const EntityId o = PostSeenObject(cell, 0);
  ASSERT_FALSE(cell.RunOn(ks["range.surface_count"], o).failed);
  for (EntityId s : ks["range.surface_normal"].Targets(*cell.snapshot()))
    cell.RunOn(ks["range.surface_normal"], s);
  const SimCell::Outcome r = cell.RunOn(ks["range.side_surfaces"], o);
  ASSERT_FALSE(r.failed) << r.reason;
  Snapshot s = cell.snapshot();
  const nlohmann::json outline =
      nlohmann::json::parse(std::get<JsonText>(s->Current(o, "object.outline")->value).text);
  const Eigen::Rotation2Dd turn(geometry::Radians(-30));
  for (const double side : {-1.0, 1.0}) {
    const geometry::Vec2 normal = turn * geometry::Vec2(-side, 0);
    const geometry::Vec2 at =
        turn * geometry::Vec2(side * 0.0085, 0.01) + geometry::Vec2(0.15, 0.15);
    EXPECT_TRUE(HasSurfaceOn(*s, o, normal, at, 0.07))
        << "the arm's inner wall facing (" << normal.transpose() << ") " << outline["walls"].dump();
  }
  for (const nlohmann::json& w : outline["walls"]) {
    if (w.value("measured", false) && w.contains("tilt_deg")) {
      EXPECT_GE(w["tilt_deg"], 28);
    }
  }
}

// The coarse scans of object `o`, the normals of its surfaces, its sides and walls, then the
// views of what the model has not measured or verified (each followed by the data
// integration) until none is left or `limit` were taken, `before_view` shown the blackboard
// before each; returns how many views were taken.
int SidesThenViews(SimCell& cell, EntityId o, int limit,
                   const std::function<void(const State&)>& before_view = nullptr) {
  Sources ks;
  EXPECT_FALSE(cell.RunOn(ks["range.surface_count"], o).failed);
  for (EntityId s : ks["range.surface_normal"].Targets(*cell.snapshot()))
    cell.RunOn(ks["range.surface_normal"], s);
  EXPECT_FALSE(cell.RunOn(ks["range.side_surfaces"], o).failed);
  EXPECT_TRUE(integration::IntegrateObject(*cell.bb, cell.session, o).ok());
  int views = 0;
  for (; views < limit && !ks["range.view_faces"].Targets(*cell.snapshot()).empty(); ++views) {
    if (before_view) before_view(*cell.snapshot());
    const SimCell::Outcome r = cell.RunOn(ks["range.view_faces"], o);
    EXPECT_FALSE(r.failed) << r.reason;
    EXPECT_TRUE(integration::IntegrateObject(*cell.bb, cell.session, o).ok());
  }
  return views;
}

// Views that end before range.view_faces' budget (kMaxViewsOfAnObject) ended because nothing
// was left to look at.
constexpr int kViewBudget = static_cast<int>(kMaxViewsOfAnObject);

// SidesThenViews, which ends within the budget with a model of `surfaces` and `vertices`;
// returns the model.
nlohmann::json ViewsEndWith(SimCell& cell, EntityId o, int surfaces, int vertices) {
  EXPECT_LT(SidesThenViews(cell, o, kViewBudget), kViewBudget) << "the views never ended";
  const nlohmann::json model = nlohmann::json::parse(
      std::get<JsonText>(cell.snapshot()->Current(o, "object.model")->value).text);
  EXPECT_EQ(model["features"]["surfaces"], surfaces) << model.dump();
  EXPECT_EQ(model["features"]["vertices"], vertices);
  return model;
}

// The same U after its walls: the views of what its model has not measured or verified (each
// followed by the data integration) keep the channel's walls, which the arms hide in part from
// a view's beams, and end with the U: 9 surfaces and 16 vertices, each a sensed plane.
TEST(ViewFacesTest, TheViewsKeepTheWallsOfAUsChannelAndEndWithTheU) {
  SimCell cell(kUScene, "u");
  const EntityId o = PostSeenObject(cell, 0);
  const nlohmann::json model = ViewsEndWith(cell, o, 9, 16);
  // Every plane a sensed one (no side of the box closes it), none rejected.
  for (const nlohmann::json& p : model["planes"]) {
    EXPECT_TRUE(p["status"] == "verified" || p["status"] == "hypothesized") << p.dump();
  }
}

// A notch: towers 102 mm tall either side of a middle 31 mm tall and 27 mm wide, 59 mm deep.
// Its views end with the notch, 9 surfaces and 16 vertices, no measured surface rejected: where
// the model's middle top reached beyond the object's end (its box side there not yet measured),
// a view's beams passed the top's end and read the face below it, which says the top is smaller
// than the model has it, not that it is not there.
TEST(ViewFacesTest, ReadingsBeyondWhereAFaceWasMeasuredDoNotRejectIt) {
  SimCell cell(R"({"format": "aex-scene/1", "name": "notch",
      "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
      "objects": [{"id": "notch", "shape": {"type": "union", "parts": [
        {"type": "box", "size": [0.0398, 0.0588, 0.1022],
         "pose": {"position": [-0.0333, 0, 0], "rpy_deg": [0, 0, 0]}},
        {"type": "box", "size": [0.0268, 0.0588, 0.0312],
         "pose": {"position": [0, 0, 0], "rpy_deg": [0, 0, 0]}},
        {"type": "box", "size": [0.0192, 0.0588, 0.1022],
         "pose": {"position": [0.0230, 0, 0], "rpy_deg": [0, 0, 0]}}]},
        "pose": {"position": [0.2208, 0.2157, 0], "rpy_deg": [0, 0, 290.39]}}]})",
               "notch");
  const EntityId o = PostSeenObject(cell, 0);
  ViewsEndWith(cell, o, 9, 16);
  Snapshot s = cell.snapshot();
  for (EntityId surface : s->Children(o, EntityKind::kSurface)) {
    for (const Descriptor* d : s->History(surface, "surface.plane"))
      EXPECT_NE(d->status, DescriptorStatus::kRejected) << s->entity(surface)->label;
  }
}

// A block 60 x 50 x 40 mm whose side facing +x is cut below 15 mm by an undercut facing
// `below_deg` under the horizontal, turned `turn_deg` about the vertical from +x, explored by the
// coarse scans, the sides and the views (each followed by the data integration) to the end.
struct UndercutOutcome {
  bool part_listed = false;  // a part of a face no measurement came near was asked for
  int views = 0, surfaces = 0;
  // Of the flange (the laser's beam through the calibrated mount) for the looks at the part,
  // from straight down.
  std::vector<double> part_flange_tilts_deg;
  double undercut_deg = 180;                // the model's plane nearest the undercut's, how far off
  std::vector<double> suspected_turns_deg;  // of the faces the looks suspected, from the side's
};
UndercutOutcome ExploreUndercut(double below_deg, double turn_deg, int seed = 1) {
  const double b = geometry::Radians(below_deg), t = geometry::Radians(turn_deg);
  const Vec3 n(std::cos(b) * std::cos(t), std::cos(b) * std::sin(t), -std::sin(b));
  const double offset = n.dot(Vec3(0.03, 0, 0.015));
  SimCell cell(R"({"format": "aex-scene/1", "name": "undercut", "seed": )" + std::to_string(seed) +
                   R"(,
      "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
      "objects": [{"id": "block", "shape": {"type": "halfspaces", "planes": [
        [1, 0, 0, 0.03], [-1, 0, 0, 0.03], [0, 1, 0, 0.025], [0, -1, 0, 0.025],
        [0, 0, 1, 0.04], [0, 0, -1, 0], [)" +
                   std::to_string(n.x()) + ", " + std::to_string(n.y()) + ", " +
                   std::to_string(n.z()) + ", " + std::to_string(offset) + R"(]]},
        "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, 0]}}]})",
               "undercut");
  UndercutOutcome out;
  const EntityId o = PostSeenObject(cell, 0);
  out.views = SidesThenViews(cell, o, kViewBudget, [&](const State& s) {
    const nlohmann::json pending =
        nlohmann::json::parse(std::get<JsonText>(s.Current(o, "object.verification")->value).text);
    for (const nlohmann::json& f : pending["faces"]) out.part_listed |= f.value("part", false);
  });
  const nlohmann::json model = nlohmann::json::parse(
      std::get<JsonText>(cell.snapshot()->Current(o, "object.model")->value).text);
  out.surfaces = model["features"]["surfaces"];
  // The part is below the side's middle: its looks are the focused ones aimed under 15 mm.
  const nlohmann::json views = nlohmann::json::parse(
      std::get<JsonText>(cell.snapshot()->Current(o, "object.views")->value).text);
  for (const nlohmann::json& v : views) {
    if (v.value("focused", false) && v.contains("beam") && v["face"]["point"][2] < 0.015) {
      const Vec3 beam(v["beam"][0], v["beam"][1], v["beam"][2]);
      const geometry::Pose flange =
          knowledge_sources::FlangeFor(*cell.arm->Mount("range"), Vec3::Zero(), beam);
      out.part_flange_tilts_deg.push_back(
          geometry::Degrees(std::acos(-flange.Rotate(Vec3::UnitZ()).z())));
    }
    for (const nlohmann::json& f : v.value("suspected_faces", nlohmann::json::array())) {
      const nlohmann::json& normal = f["normal"];
      out.suspected_turns_deg.push_back(
          geometry::Degrees(std::atan2(normal[1].get<double>(), normal[0].get<double>())));
    }
  }
  for (const nlohmann::json& p : model["planes"]) {
    const Vec3 q(p["normal"][0], p["normal"][1], p["normal"][2]);
    out.undercut_deg =
        std::min(out.undercut_deg, geometry::Degrees(std::acos(std::clamp(q.dot(n), -1.0, 1.0))));
  }
  return out;
}

// The views ended, a part of a face was asked for, and the model has the block's 7 surfaces,
// the undercut's within 2 deg.
void ExpectTheUndercutFound(double below_deg, double turn_deg) {
  const UndercutOutcome r = ExploreUndercut(below_deg, turn_deg);
  EXPECT_LT(r.views, kViewBudget) << "the views never ended";
  EXPECT_TRUE(r.part_listed);
  EXPECT_EQ(r.surfaces, 7);
  EXPECT_LT(r.undercut_deg, 2.0);
}

// An undercut 35 deg below the horizontal under the block's +x side. The side, measured half-way
// up, reaches down to the table in the convex model; the part of it that no measurement came
// near is listed to verify, and a look at it with the beam tilted as far as the wrist lets it
// (the undercut is met at 65.5 deg) finds the undercut: 7 surfaces, the undercut's within 2 deg.
TEST(ViewFacesTest, ALookAtThePartOfASideNoMeasurementCameNearFindsTheUndercutBelowIt) {
  ExpectTheUndercutFound(35, 0);
}

// The undercut turned 35 deg about the vertical from the side above it: the look along the
// side's normal meets it at 73 deg, beyond the laser; a look turned 40 deg toward it, at 66.
TEST(ViewFacesTest, AnUndercutTurnedFromTheSideAboveItIsFoundByATurnedLookAtThePart) {
  ExpectTheUndercutFound(35, 35);
}

// The look at a part takes the flange to the wrist's own limit, 60 deg from straight down (the
// arm's check of the flange's pose decides, not a margin on the beam): the beam is the laser's
// through the calibrated mount, turned a little from the flange's axis, so the beam that puts the
// flange there is found (within 0.01 deg) whichever way the calibration turns it; the beam at 60
// deg and then at 59.5 are what is left where the arm's check refuses that. An undercut 39.8 deg
// below the horizontal is met at 69.8 deg with the flange at the limit, within the laser's 70;
// with the beam at 60 or 59.5 the flange stopped 0.03 to 0.39 deg short (by the seed's
// calibration), and with seeds 1 and 3 the laser met the undercut beyond 70 deg: 6 surfaces.
TEST(ViewFacesTest, ALookAtAPartPutsTheFlangeAtTheWristsLimit) {
  for (const int seed : {1, 2, 3, 6}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const UndercutOutcome r = ExploreUndercut(39.8, 0, seed);
    ASSERT_FALSE(r.part_flange_tilts_deg.empty());
    EXPECT_NEAR(*std::max_element(r.part_flange_tilts_deg.begin(), r.part_flange_tilts_deg.end()),
                60.0, 0.01);
    EXPECT_EQ(r.surfaces, 7);
    EXPECT_LT(r.undercut_deg, 2.0);
  }
}

// An undercut 38 deg below the horizontal turned 20 deg from the side above it is met at 70.5 deg
// both by the look along the side's normal and by the one turned 40 deg: beyond the laser. The
// first look reads the table under the side inside the model, bounded by the undercut's foot; the
// face that meets the table there is suspected, turned as its foot, and a look of its own along
// it (at 68 deg) finds it. Without the suspicion the model has 6 surfaces.
TEST(ViewFacesTest, TheTableReadInsideTheModelDirectsALookAtTheFaceItsFootBounds) {
  const UndercutOutcome r = ExploreUndercut(38, 20);
  ASSERT_FALSE(r.suspected_turns_deg.empty());
  EXPECT_NEAR(r.suspected_turns_deg.front(), 20.0, 3.0);
  EXPECT_EQ(r.surfaces, 7);
  EXPECT_LT(r.undercut_deg, 2.0);
}

// A box under 6 mm tall is a thin object's (the pad's composite imprint takes it): no view is
// offered for it, while one is for a block's box with its height, before any model.
TEST(ViewFacesTest, AThinObjectsBoxGetsNoView) {
  auto cell = SimCell::FromSceneFile("experiment-6.json");
  Sources ks;
  const auto post = [&](int i) {
    const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(cell->scene.objects[i]);
    const Box3 b = truth.polyhedron.Bounds();
    return cell->PostObject(truth.id, b.Center(), b);
  };
  const EntityId key = post(3), block = post(1);
  const std::vector<EntityId> targets = ks["range.view_faces"].Targets(*cell->snapshot());
  EXPECT_EQ(std::count(targets.begin(), targets.end(), key), 0);
  EXPECT_EQ(std::count(targets.begin(), targets.end(), block), 1);
}

TEST(ScanWorkspaceTest, FindsTheThreeLargerObjectsOfScene8WithoutTheCamera) {
  auto cell = SimCell::FromSceneFile("experiment-8.json");
  Sources ks;
  ASSERT_EQ(ks["range.scan_workspace"].Targets(*cell->snapshot()),
            std::vector<EntityId>{cell->workspace});
  const SimCell::Outcome r = cell->RunOn(ks["range.scan_workspace"], cell->workspace);
  ASSERT_FALSE(r.failed) << r.reason;
  EXPECT_GT(r.robot_time_s, 60.0);  // far slower than a look with the camera
  Snapshot s = cell->snapshot();
  const std::vector<EntityId> objects = s->Children(cell->workspace, EntityKind::kObject);
  EXPECT_EQ(std::get<int64_t>(s->Current(cell->workspace, "workspace.object_count")->value),
            static_cast<int64_t>(objects.size()));
  int larger_found = 0;
  for (const drivers::sim::SceneObject& obj : cell->scene.objects) {
    const drivers::sim::TruthObject t = *drivers::sim::GroundTruth(obj);
    double best = 1e9;
    for (EntityId o : objects) {
      best = std::min(
          best,
          (std::get<Vec3>(s->Current(o, "object.position")->value) - t.centroid).head<2>().norm());
    }
    const bool thin = t.polyhedron.Bounds().Size().z() < 0.005;
    std::cout << obj.id << ": nearest found centroid " << best * 1000 << " mm away\n";
    if (!thin) {
      EXPECT_LT(best, 0.004) << obj.id;
      larger_found += best < 0.004 ? 1 : 0;
    }
  }
  EXPECT_EQ(larger_found, 3);
  EXPECT_LE(objects.size(), 4u);
  EXPECT_TRUE(ks["range.scan_workspace"].Targets(*s).empty());
}

// An object the camera saw where nothing stands (the top of a tall object seen shifted outward
// falls on the table beside it): the scans of its box read only the table. It is no object: its
// position and box are rejected, with the reason, and nothing else is posted; the action did not
// fail (the scheduler does not try it again).
TEST(SurfaceCountTest, AnObjectSeenWhereTheScansReadOnlyTheTableIsNoObject) {
  auto owned = SimCell::FromSceneFile("experiment-1.json");
  SimCell& cell = *owned;
  Sources ks;
  const EntityId none = cell.PostObject("nothing", Vec3(0.25, 0.25, 0),
                                        Box3(Vec3(0.24, 0.24, 0), Vec3(0.26, 0.26, 0)));
  const SimCell::Outcome nothing_there = cell.RunOn(ks["range.surface_count"], none);
  EXPECT_FALSE(nothing_there.failed) << nothing_there.reason;
  EXPECT_EQ(nothing_there.descriptors, 0u);
  Snapshot s = cell.snapshot();
  EXPECT_EQ(s->Current(none, "object.position"), nullptr);
  EXPECT_EQ(s->Current(none, "object.bbox"), nullptr);
  const std::vector<const blackboard::Descriptor*> was = s->History(none, "object.position");
  ASSERT_FALSE(was.empty());
  EXPECT_EQ(was.back()->status, blackboard::DescriptorStatus::kRejected);
}

TEST(RangeFailuresTest, EachBadCaseIsAFailedOutcomeWithAReasonAndNoDescriptors) {
  auto cell = SimCell::FromSceneFile("experiment-1.json");
  Sources ks;
  const EntityId o = PostSeenObject(*cell, 0);
  // No laser.
  cell->devices.range = nullptr;
  for (auto& k : ks.list) {
    const SimCell::Outcome r =
        cell->RunOn(*k, k->spec().name == "range.scan_workspace" ? cell->workspace : o);
    EXPECT_TRUE(r.failed) << k->spec().name;
    EXPECT_EQ(r.reason, "sensor failed: no laser in this cell") << k->spec().name;
    EXPECT_EQ(r.descriptors, 0u);
  }
  cell->devices.range = cell->laser;
  // A target that has vanished: an entity with no box.
  const EntityId ghost = cell->PostObject("ghost");
  const SimCell::Outcome gone = cell->RunOn(ks["range.surface_count"], ghost);
  EXPECT_TRUE(gone.failed);
  EXPECT_EQ(gone.reason, "target vanished: the object has no box any more");
  // An object out of the arm's reach.
  const EntityId out_of_reach =
      cell->PostObject("away", Vec3(1.5, 0.1, 0), Box3(Vec3(1.49, 0.09, 0), Vec3(1.51, 0.11, 0)));
  for (const char* name : {"range.centroid_height", "range.surface_type", "range.surface_count",
                           "range.segment_image"}) {
    const SimCell::Outcome r = cell->RunOn(ks[name], out_of_reach);
    EXPECT_TRUE(r.failed) << name;
    EXPECT_EQ(r.reason.rfind("unreachable: ", 0), 0u) << name << ": " << r.reason;
    EXPECT_EQ(r.descriptors, 0u);
  }
}

TEST(RangeFailuresTest, AScanWithEveryReadingMissingFails) {
  std::ifstream in(aex::testing::kSourceDir + "/scenes/experiment-1.json");
  nlohmann::json scene = nlohmann::json::parse(in);
  scene["faults"] = {{{"sensor", "range"}, {"mode", "dropout"}, {"probability", 1.0}}};
  SimCell cell(scene.dump(), "all dropouts");
  Sources ks;
  const EntityId o = PostSeenObject(cell, 0);
  const SimCell::Outcome ws = cell.RunOn(ks["range.scan_workspace"], cell.workspace);
  EXPECT_TRUE(ws.failed);
  EXPECT_EQ(ws.reason, "no return: every reading of the workspace scan was missing");
  const SimCell::Outcome img = cell.RunOn(ks["range.segment_image"], o);
  EXPECT_EQ(img.reason, "no return: every reading of the range image was missing");
  const SimCell::Outcome type = cell.RunOn(ks["range.surface_type"], o);
  EXPECT_EQ(type.reason, "no return: every reading of the profile was missing");
  const SimCell::Outcome height = cell.RunOn(ks["range.centroid_height"], o);
  EXPECT_EQ(height.reason.rfind("no return: ", 0), 0u) << height.reason;
  EXPECT_EQ(height.descriptors, 0u);
  EXPECT_EQ(cell.snapshot()->Current(o, "object.surface_type"), nullptr);
}

}  // namespace
}  // namespace aex::knowledge_sources::range
