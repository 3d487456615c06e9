#include "knowledge_sources/vision/localize.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "drivers/sim/camera.h"

namespace aex::knowledge_sources::vision {
namespace {

using namespace aex::drivers::sim;

struct Measured {
  int found = 0, expected = 0;
  double worst_mm = 0;
};

// Localises the objects of a scene in its simulated image and matches them to the truth;
// `vision` overrides the camera's settings (its noise, its calibration), `seed` the scene's; with
// `on_table` only what lies on the table counts, as vision.localize_objects has it.
Measured LocalizeScene(const std::string& name, const nlohmann::json& vision = {}, int seed = 0,
                       bool on_table = false) {
  const std::string rules = std::string(AEX_SOURCE_DIR) + "/rules/sensor_profiles.json";
  const ProfileKeys keys = *LoadProfileKeys(rules);
  std::ifstream in(std::string(AEX_SOURCE_DIR) + "/scenes/" + name + ".json");
  nlohmann::json j = nlohmann::json::parse(in);
  if (!vision.is_null()) j["sensors"]["vision"] = vision;
  if (seed != 0) j["seed"] = seed;
  const Scene scene = *ParseScene(j.dump(), name, keys);
  const World world = *World::Create(scene);
  const Profiles profiles = *Profiles::Load(rules, scene);
  SimCamera camera(&world, profiles, nullptr);
  auto frame = camera.Capture();
  EXPECT_TRUE(frame.ok());
  LocalizeOptions options;
  if (on_table) {
    options.table_area.Extend(scene.workspace.min().head<2>() + geometry::Vec2(0.002, 0.002));
    options.table_area.Extend(scene.workspace.max().head<2>() - geometry::Vec2(0.002, 0.002));
  }
  Result<Localization> loc = LocalizeObjects(*frame, scene.workspace.min().z(), options);
  EXPECT_TRUE(loc.ok()) << loc.status().ToString();
  Measured m;
  m.expected = static_cast<int>(scene.objects.size());
  if (!loc.ok()) return m;
  m.found = static_cast<int>(loc->regions.size());
  for (const SceneObject& o : scene.objects) {
    const TruthObject t = *GroundTruth(o);
    double best = 1e9;
    for (const Region& r : loc->regions)
      best = std::min(best, (r.position - t.centroid).head<2>().norm());
    m.worst_mm = std::max(m.worst_mm, best * 1000);
  }
  std::printf("%s: %d of %d objects, worst 2-D centroid error %.2f mm\n", name.c_str(), m.found,
              m.expected, m.worst_mm);
  return m;
}

TEST(LocalizeTest, FindsEveryObjectOfScenes1To6) {
  for (const char* name : {"experiment-1", "experiment-2", "experiment-3", "experiment-4",
                           "experiment-5", "experiment-6"}) {
    const Measured m = LocalizeScene(name);
    EXPECT_EQ(m.found, m.expected) << name;
    // The region is where the top appears in perspective: a tall object's lies off its
    // centroid by several millimetres.
    EXPECT_LT(m.worst_mm, 10.0) << name;
  }
}

// Four times the default profile's grey noise (8 levels) and the camera's calibration errors
// (2 mm, 1.2 deg), five draws: every object still found once (the whole table was one object,
// or the dark beyond its edge a second one, before).
TEST(LocalizeTest, NoisyImagesAndACameraOffItsCalibrationFindEachObjectOnce) {
  for (const char* name : {"experiment-1", "experiment-6"}) {
    for (int seed = 1; seed <= 5; ++seed) {
      const Measured m = LocalizeScene(
          name, {{"grey_noise", 8.0}, {"calibration_m", 0.002}, {"calibration_deg", 1.2}}, seed,
          true);
      EXPECT_EQ(m.found, m.expected) << name << " seed " << seed;
      // Where the camera believes it is: 1.2 deg at 0.42 m is 9 mm, the offset 2 mm more, and
      // a tall object's top lies off its centroid in perspective (up to 10 mm, as above).
      EXPECT_LT(m.worst_mm, 20.0) << name << " seed " << seed;
    }
  }
}

TEST(LocalizeTest, DarkAndEmptyImagesAreAFailureWithAReason) {
  drivers::CameraFrame f;
  f.intrinsics.fx = f.intrinsics.fy = 600;
  f.intrinsics.cx = 256;
  f.intrinsics.cy = 240;
  EXPECT_EQ(LocalizeObjects(f, 0.0).status().message(), "the camera image is empty or malformed");
  f.image.width = 512;
  f.image.height = 480;
  f.image.pixels.assign(512 * 480, 0);
  EXPECT_EQ(LocalizeObjects(f, 0.0).status().code(), StatusCode::kFailedPrecondition);
  f.image.pixels.assign(512 * 480, 255);
  EXPECT_EQ(LocalizeObjects(f, 0.0).status().code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace aex::knowledge_sources::vision
