// The looks of range.view_faces through the engine, on generated scenes: a turned look that the
// arm cannot take as far as 40 deg is turned less, never the look before it again; a suspected
// undercut facing a neighbour is looked at from the side clear of it; a concave model's part
// that nothing measured is looked at, and what the look finds facing otherwise is not taken; the
// face across from a surface with the model's material in front of it is looked for and found;
// a look whose deeper layer the arm cannot reach keeps what its first layers read; a first look
// blocked along a face is taken turned.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "drivers/sim/profiles.h"
#include "drivers/sim/random_scene.h"
#include "explore.h"
#include "geometry/angles.h"

namespace aex::exploration {
namespace {

using namespace aex::blackboard;
using testing::Explore;
using testing::Explored;

geometry::Vec3 Vec(const nlohmann::json& a) { return geometry::Vec3(a[0], a[1], a[2]); }

// Whether two views were aimed at one face: normals within 5 deg, points within 10 mm.
bool AtTheSameFace(const nlohmann::json& a, const nlohmann::json& b) {
  const geometry::Vec3 na = Vec(a["face"]["normal"]), nb = Vec(b["face"]["normal"]);
  return na.normalized().dot(nb.normalized()) > std::cos(geometry::Radians(5)) &&
         (Vec(a["face"]["point"]) - Vec(b["face"]["point"])).norm() < 0.010;
}

// The generated scene of `seed`, convex or concave, in the noise's draw `draw` (drawn anew as
// the generality report's draws are: the scene's seed plus a million times the draw).
nlohmann::json GeneratedScene(uint64_t seed,
                              drivers::sim::RandomKind kind = drivers::sim::RandomKind::kConvex,
                              uint64_t draw = 0) {
  const std::string profiles = testing::kSource + "/rules/sensor_profiles.json";
  drivers::sim::RandomSceneOptions options;
  options.seed = seed;
  options.kind = kind;
  Result<std::string> text =
      drivers::sim::RandomSceneJson(options, *drivers::sim::LoadProfileKeys(profiles));
  EXPECT_TRUE(text.ok()) << text.status().ToString();
  if (!text.ok()) return nlohmann::json::object();
  nlohmann::json scene = nlohmann::json::parse(*text);
  scene["seed"] = scene["seed"].get<uint64_t>() + 1000000 * draw;
  return scene;
}

// The report's object whose truth is `id`; null when there is none.
const nlohmann::json* ReportOf(const Explored& run, const std::string& id) {
  for (const nlohmann::json& o : run.report["objects"]) {
    if (o.contains("truth") && o["truth"].is_object() && o["truth"]["id"] == id) return &o;
  }
  return nullptr;
}

// The views of every object on the blackboard.
std::vector<nlohmann::json> AllViews(const Explored& run) {
  std::vector<nlohmann::json> out;
  Snapshot s = run.engine->snapshot();
  for (EntityId o : s->EntitiesOfKind(EntityKind::kObject)) {
    if (const Descriptor* d = s->Current(o, "object.views"))
      out.push_back(nlohmann::json::parse(std::get<JsonText>(d->value).text));
  }
  return out;
}

// random-convex-1036's o3-15-faces stands 20 mm from the cell's -x edge with a small undercut
// (311 mm2) below its side facing -y, turned 41 deg from it toward the edge: the looks along the
// side and 40 deg to the other side miss it, and the look 40 deg toward the edge needs the laser
// beyond the arm's reach. That look is taken turned less (30 or 20 deg), not along the side again
// (as it was: the model then lacked the undercut, 14 surfaces of 15). Every turned look's beam
// is 10 deg and more from each earlier look's at the same face; the model is exact.
TEST(ViewsTest, ATurnedLookTheArmCannotTakeSoFarIsTurnedLessNotRepeated) {
  const aex::testing::TempDir dir;
  const Explored run = Explore(GeneratedScene(1036), dir);
  ASSERT_TRUE(run.engine);
  const nlohmann::json* object = ReportOf(run, "o3-15-faces");
  ASSERT_NE(object, nullptr);
  EXPECT_EQ((*object)["features"]["surfaces"], 15);
  EXPECT_EQ((*object)["features"]["vertices"], 26);

  int turned = 0;
  for (const nlohmann::json& views : AllViews(run)) {
    for (size_t i = 0; i < views.size(); ++i) {
      const nlohmann::json& v = views[i];
      if (!v.contains("turn_deg") || !v.contains("beam")) continue;
      ++turned;
      const geometry::Vec3 beam = Vec(v["beam"]);
      for (size_t k = 0; k < i; ++k) {
        const nlohmann::json& w = views[k];
        if (!w.contains("beam") || !AtTheSameFace(w, v)) continue;
        const geometry::Vec3 before = Vec(w["beam"]);
        const double apart =
            std::acos(std::clamp(beam.normalized().dot(before.normalized()), -1.0, 1.0));
        EXPECT_GT(apart, geometry::Radians(10)) << "look " << i << " repeats look " << k;
      }
    }
  }
  EXPECT_GT(turned, 0);
}

// random-convex-1063's o1-13-faces has an undercut (1125 mm2, facing 35 deg down toward -y, +x)
// that faces its neighbour o3-11-faces, 70 mm off: from the undercut's own direction the way to
// the laser runs through o3. A look at a part of the side above it reads table inside the
// model and suspects the face; the suspected face is the model's cut by the plane through its
// foot (before, the centre of the foot and the whole part: 21 mm from the face), and the looks
// at it are turned first to the side clear of o3. The model is exact.
TEST(ViewsTest, AnUndercutFacingANeighbourIsFoundByTheLooksAtItsSuspectedFace) {
  const nlohmann::json scene = GeneratedScene(1063);
  const aex::testing::TempDir dir;
  const Explored run = Explore(scene, dir);
  ASSERT_TRUE(run.engine);
  const nlohmann::json* object = ReportOf(run, "o1-13-faces");
  ASSERT_NE(object, nullptr);
  EXPECT_EQ((*object)["features"]["surfaces"], 13);
  EXPECT_EQ((*object)["features"]["vertices"], 22);
  // The undercut: of the truth's faces turned down (by the object's yaw), the one facing o3.
  geometry::Vec3 at, toward;
  for (const nlohmann::json& o : scene["objects"]) {
    const nlohmann::json& p = o["pose"]["position"];
    (o["id"] == "o1-13-faces" ? at : toward) = geometry::Vec3(p[0], p[1], 0);
    if (o["id"] == "o3-11-faces") break;
  }
  geometry::Vec3 undercut = geometry::Vec3::Zero();
  for (const nlohmann::json& o : scene["objects"]) {
    if (o["id"] != "o1-13-faces") continue;
    const double yaw = geometry::Radians(o["pose"]["rpy_deg"][2].get<double>());
    for (const nlohmann::json& p : o["shape"]["planes"]) {
      const geometry::Vec3 n =
          geometry::Vec3(std::cos(yaw) * p[0].get<double>() - std::sin(yaw) * p[1].get<double>(),
                         std::sin(yaw) * p[0].get<double>() + std::cos(yaw) * p[1].get<double>(),
                         p[2].get<double>())
              .normalized();
      if (n.z() < -0.3 && n.z() > -0.9 &&
          n.dot((toward - at).normalized()) > undercut.dot((toward - at).normalized()))
        undercut = n;
    }
  }
  ASSERT_GT(undercut.norm(), 0.5);
  // A view suspected it (its guessed normal within 5 deg), and a look aimed at that suspicion
  // measured it, turned.
  bool suspected = false, found_turned = false;
  for (const nlohmann::json& views : AllViews(run)) {
    for (const nlohmann::json& v : views) {
      for (const nlohmann::json& f : v.value("suspected_faces", nlohmann::json::array()))
        suspected = suspected ||
                    Vec(f["normal"]).normalized().dot(undercut) > std::cos(geometry::Radians(5));
      if (!v.contains("turn_deg") ||
          Vec(v["face"]["normal"]).normalized().dot(undercut) < std::cos(geometry::Radians(5)))
        continue;
      for (const nlohmann::json& n : v.value("new_surfaces", nlohmann::json::array()))
        found_turned = found_turned ||
                       Vec(n["normal"]).normalized().dot(undercut) > std::cos(geometry::Radians(2));
    }
  }
  EXPECT_TRUE(suspected);
  EXPECT_TRUE(found_turned);
}

// Whether a view that `picked` takes found a new surface facing as the face it was aimed at
// (within 5 deg): the face looked for there.
bool FoundWhereAimed(const std::vector<nlohmann::json>& all,
                     const std::function<bool(const nlohmann::json&)>& picked) {
  for (const nlohmann::json& views : all) {
    for (const nlohmann::json& v : views) {
      if (!picked(v)) continue;
      const geometry::Vec3 n = Vec(v["face"]["normal"]).normalized();
      for (const nlohmann::json& f : v.value("new_surfaces", nlohmann::json::array())) {
        if (Vec(f["normal"]).normalized().dot(n) > std::cos(geometry::Radians(5))) return true;
      }
    }
  }
  return false;
}

// A view aimed at a part of a face that its measurements left unseen (a focused one) found the
// face hidden there.
bool FoundBehindAPart(const std::vector<nlohmann::json>& all) {
  return FoundWhereAimed(all, [](const nlohmann::json& v) { return v.value("focused", false); });
}

// A view for a face across from a surface with the model's material in front of it (the
// integration's) found that face.
bool FoundAcross(const std::vector<nlohmann::json>& all) {
  return FoundWhereAimed(all, [](const nlohmann::json& v) { return v["face"].contains("across"); });
}

// The report's object `id` (null when there is none) and every object's views, from an
// exploration of the generated scene of `seed` (concave unless told).
struct Looked {
  nlohmann::json object;
  std::vector<nlohmann::json> views;
};
// Object `id` of the generated scene of `seed` as explored, in the noise's draw `draw`, with
// every object's views.
Looked ExploreGenerated(uint64_t seed, const std::string& id,
                        drivers::sim::RandomKind kind = drivers::sim::RandomKind::kConcave,
                        uint64_t draw = 0) {
  const aex::testing::TempDir dir;
  const Explored run = Explore(GeneratedScene(seed, kind, draw), dir);
  Looked out;
  if (!run.engine) return out;
  if (const nlohmann::json* o = ReportOf(run, id)) out.object = *o;
  out.views = AllViews(run);
  return out;
}

// The object's surfaces and vertices as reported; -1 and -1 when the report has no such object.
std::pair<int, int> Counts(const Looked& l) {
  if (!l.object.is_object()) return {-1, -1};
  return {l.object["features"]["surfaces"].get<int>(), l.object["features"]["vertices"].get<int>()};
}

// random-concave-1037's o1-T: the side of the T's stem under the bar's +x end is seen by no
// view of the bar's end, and the concave model carried the end's plane down over it (an L: 8
// surfaces, 12 vertices, in every draw of the noise before). The part of the end's face that
// nothing measured is asked for and looked at along it, which finds the stem's side set back
// from it: the model is exact.
TEST(ViewsTest, TheFaceAConcaveModelFilledOverIsFoundByTheLookAtThatPart) {
  const Looked t = ExploreGenerated(1037, "o1-T");
  EXPECT_EQ(t.object.value("category", ""), "concave");
  EXPECT_EQ(Counts(t), std::pair(9, 16));
  EXPECT_TRUE(FoundBehindAPart(t.views));
}

// random-concave-1044's o2-U stands 10 mm from a notch turned 15 deg from it: a look at a part
// of the U's side past its arm reads the notch's face too. That face, not facing as the part
// looked at, is no face of the U (before, it became one, 34 deg off every face of the U): the
// U is exact, every normal within 1 deg.
TEST(ViewsTest, ANeighboursFaceALookAtAPartReadsIsNoFaceOfTheObject) {
  const Looked u = ExploreGenerated(1044, "o2-U");
  EXPECT_EQ(Counts(u), std::pair(9, 16));
  EXPECT_LT(u.object["truth"]["errors"]["normal_deg_max"].get<double>(), 1.0);
  int rejected = 0;
  for (const nlohmann::json& views : u.views) {
    for (const nlohmann::json& v : views) {
      for (const nlohmann::json& r : v.value("rejected_patches", nlohmann::json::array()))
        rejected += r.value("why", "").starts_with("not facing as the part looked at");
    }
  }
  EXPECT_GT(rejected, 0);
}

// random-concave-1025's o2-T: the step's bar, 16 mm tall, runs through the T's box 13 mm beyond
// the T's back, and the step's coarse scans, read from high above its 111 mm post, measured the
// post's top only. A view of the T read the bar's top where the boxes overlap, 24 mm beyond the
// T's verified back, which bounds every point measured on the T, and beyond no face of the
// step's: that patch is the step's, rejected (before, the T took it as a face of its own: 10
// surfaces and 18 vertices, 23 mm off, in four draws of six). The T is exact, and so is the
// step, whose own views measured its bar (in this draw until the looks at the parts of faces
// no measurement came near grew wide enough to reach the corners of a face: since, the bar's
// top is read by a look at the part of the step's side above it and rejected as facing
// otherwise than the part, and the step is its post alone, 6 surfaces; it is exact in the other
// five draws).
TEST(ViewsTest, APatchBeyondAFaceThatBoundsTheObjectInANeighboursBoxIsTheNeighbours) {
  const aex::testing::TempDir dir;
  const Explored run = Explore(GeneratedScene(1025, drivers::sim::RandomKind::kConcave, 1), dir);
  ASSERT_TRUE(run.engine);
  const nlohmann::json* t = ReportOf(run, "o2-T");
  const nlohmann::json* step = ReportOf(run, "o3-step");
  ASSERT_NE(t, nullptr);
  ASSERT_NE(step, nullptr);
  EXPECT_EQ((*t)["features"]["surfaces"], 9);
  EXPECT_EQ((*t)["features"]["vertices"], 16);
  EXPECT_LT((*t)["truth"]["errors"]["vertex_mm_rms"].get<double>(), 2.0);
  int beyond = 0;
  for (const nlohmann::json& views : AllViews(run)) {
    for (const nlohmann::json& v : views) {
      for (const nlohmann::json& r : v.value("rejected_patches", nlohmann::json::array()))
        beyond += r.value("why", "").starts_with("beyond a face that bounds the object");
    }
  }
  EXPECT_GT(beyond, 0);
}

// random-concave-1023's o2-U, 20 mm tall: no view saw the inner wall of one arm, and the cell
// of the slot, one with that arm, was filled by the arm's top (a box, 6 surfaces and 8 vertices,
// in every draw of the noise before). The other arm's inner wall has that material in front of
// its readings; the look for the face across from it finds the missing wall: the U is exact.
TEST(ViewsTest, TheWallAcrossFromOneTheModelFilledInFrontOfIsFound) {
  const Looked u = ExploreGenerated(1023, "o2-U");
  EXPECT_EQ(Counts(u), std::pair(9, 16));
  EXPECT_TRUE(FoundAcross(u.views));
}

// random-concave-1027's o2-notch: a notch 25 mm wide and 79 mm deep, whose floor a look at the
// top does not reach (beyond the laser's 140 mm). Both walls were measured, each with the
// model's material in front (the notch filled: a box in every draw before); a focused look (the
// one down between the walls, from where their readings end, or, now that looks settling the
// model's faces to verify count as progress, the one at the part of the side below the notch
// that comes before it) finds the floor: the notch is exact.
TEST(ViewsTest, TheFloorBetweenTwoWallsTheModelFilledBetweenIsFound) {
  const Looked n = ExploreGenerated(1027, "o2-notch");
  EXPECT_EQ(Counts(n), std::pair(9, 16));
  bool floor = false;
  for (const nlohmann::json& views : n.views) {
    for (const nlohmann::json& v : views) {
      if (!v.value("focused", false)) continue;
      for (const nlohmann::json& f : v.value("new_surfaces", nlohmann::json::array()))
        floor = floor || Vec(f["normal"]).normalized().z() > std::cos(geometry::Radians(2));
    }
  }
  EXPECT_TRUE(floor);
}

// random-concave-1044's o3-notch stands with a neighbour close before its -y side: the first
// look at the box's side there reads its first layer and then cannot get the tool to the
// second. What the first layer read is the view's (before, the whole view was dropped as
// blocked, and the notch's side toward the neighbour was closed by the box: 8 surfaces of 9 in
// every draw of the noise): the notch is exact.
TEST(ViewsTest, ALookWhoseDeeperLayerIsBlockedKeepsWhatItsFirstLayersRead) {
  const Looked n = ExploreGenerated(1044, "o3-notch");
  EXPECT_EQ(Counts(n), std::pair(9, 16));
  bool kept = false;
  for (const nlohmann::json& views : n.views) {
    for (const nlohmann::json& v : views) {
      if (!v.contains("blocked_layers")) continue;
      EXPECT_NE(v["outcome"], "blocked") << v.dump();
      EXPECT_GE(v["layers"].get<int>(), 1);
      EXPECT_TRUE(v["blocked_layers"]["reason"].get<std::string>().starts_with("unreachable"));
      kept = kept || !v.value("new_surfaces", nlohmann::json::array()).empty();
    }
  }
  EXPECT_TRUE(kept);
}

// random-convex-1045's o2-8-faces has a neighbour close before its -y side: every direction
// along the box's side there is blocked (the tool would hit the neighbour), and so are the
// looks turned 40 deg to the one side. A look turned 40 deg to the other side measures the
// object's face there (once, turned looks that found nothing ended the object's exploration for
// want of progress: 6 of its 8 surfaces; then the first look at the side took the turned beam
// in the same action, now a look at a part of the side no measurement came near, aimed lower
// on it, comes first and is not blocked): the object is exact.
TEST(ViewsTest, ASideBlockedAlongItsNormalIsMeasuredByATurnedLook) {
  const Looked o = ExploreGenerated(1045, "o2-8-faces", drivers::sim::RandomKind::kConvex);
  EXPECT_EQ(Counts(o), std::pair(8, 12));
  bool turned = false;
  for (const nlohmann::json& views : o.views) {
    for (const nlohmann::json& v : views) {
      turned = turned || (v.contains("turn_deg") && v["turn_deg"].get<double>() != 0 &&
                          !v.value("new_surfaces", nlohmann::json::array()).empty());
    }
  }
  EXPECT_TRUE(turned);
}

// random-convex-1033's o1-10-faces, in the noise's draw 2: its small level top (222 mm2) was
// measured once by a patch, 3.4 deg off, and then covered by a wide view of a side that did not
// settle it; a face measured once that a wide view covered got no look of its own, and the
// exploration ended with it unverified. It gets a look aimed at it alone: the top is verified,
// every normal within 1 deg.
TEST(ViewsTest, AFaceMeasuredOnceThatAWideViewLeftUnsettledGetsALookOfItsOwn) {
  const Looked o = ExploreGenerated(1033, "o1-10-faces", drivers::sim::RandomKind::kConvex, 2);
  EXPECT_EQ(Counts(o), std::pair(10, 16));
  ASSERT_TRUE(o.object.is_object());
  EXPECT_LT(o.object["truth"]["errors"]["normal_deg_max"].get<double>(), 1.0);
  bool aimed_at_the_top = false;
  for (const nlohmann::json& views : o.views) {
    for (const nlohmann::json& v : views) {
      aimed_at_the_top =
          aimed_at_the_top || (v.value("focused", false) && Vec(v["face"]["normal"]).z() > 0.99 &&
                               !v.value("confirmed_surfaces", nlohmann::json::array()).empty());
    }
  }
  EXPECT_TRUE(aimed_at_the_top);
}

// random-concave-1065's o3-U, in the noise's draw 4: a tall U (104 mm) whose slot's far wall no
// view saw; the slot, one cell with that arm, was filled. Three looks each settled a part of a
// side the model asked for and measured nothing new, and the scheduler ended the object for
// want of progress before the look across the slot (a box: 6 surfaces, 8 vertices). A face of
// the model's list settled is progress: the look across finds the wall, and the U is exact.
TEST(ViewsTest, LooksThatSettleFacesToVerifyKeepTheObjectGoingToTheLookAcross) {
  const Looked u = ExploreGenerated(1065, "o3-U", drivers::sim::RandomKind::kConcave, 4);
  EXPECT_EQ(Counts(u), std::pair(9, 16));
  EXPECT_TRUE(FoundAcross(u.views));
}

}  // namespace
}  // namespace aex::exploration
