// The looks of range.view_faces through the engine, on a generated scene: a turned look that the
// arm cannot take as far as 40 deg is turned less, never the look before it again.
#include <gtest/gtest.h>

#include <cmath>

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

// random-convex-1036's o3-15-faces stands 20 mm from the cell's -x edge with a small undercut
// (311 mm2) below its side facing -y, turned 41 deg from it toward the edge: the looks along the
// side and 40 deg to the other side miss it, and the look 40 deg toward the edge needs the laser
// beyond the arm's reach. That look is taken turned less (30 or 20 deg), not along the side again
// (as it was: the model then lacked the undercut, 14 surfaces of 15). Every turned look's beam
// is 10 deg and more from each earlier look's at the same face; the model is exact.
TEST(ViewsTest, ATurnedLookTheArmCannotTakeSoFarIsTurnedLessNotRepeated) {
  const std::string profiles = testing::kSource + "/rules/sensor_profiles.json";
  drivers::sim::RandomSceneOptions options;
  options.seed = 1036;
  options.kind = drivers::sim::RandomKind::kConvex;
  Result<std::string> text =
      drivers::sim::RandomSceneJson(options, *drivers::sim::LoadProfileKeys(profiles));
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  const aex::testing::TempDir dir;
  const Explored run = Explore(nlohmann::json::parse(*text), dir);
  ASSERT_TRUE(run.engine);
  const nlohmann::json* object = nullptr;
  for (const nlohmann::json& o : run.report["objects"]) {
    if (o.contains("truth") && o["truth"].is_object() && o["truth"]["id"] == "o3-15-faces")
      object = &o;
  }
  ASSERT_NE(object, nullptr);
  EXPECT_EQ((*object)["features"]["surfaces"], 15);
  EXPECT_EQ((*object)["features"]["vertices"], 26);

  Snapshot s = run.engine->snapshot();
  int turned = 0;
  for (EntityId o : s->EntitiesOfKind(EntityKind::kObject)) {
    const Descriptor* d = s->Current(o, "object.views");
    if (d == nullptr) continue;
    const nlohmann::json views = nlohmann::json::parse(std::get<JsonText>(d->value).text);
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
        EXPECT_GT(apart, geometry::Radians(10))
            << "object " << o << ": look " << i << " repeats look " << k;
      }
    }
  }
  EXPECT_GT(turned, 0);
}

}  // namespace
}  // namespace aex::exploration
