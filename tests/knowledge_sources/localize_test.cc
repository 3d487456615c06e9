#include "knowledge_sources/vision/localize.h"

#include <gtest/gtest.h>

#include "drivers/sim/camera.h"

namespace aex::knowledge_sources::vision {
namespace {

using namespace aex::drivers::sim;

struct Measured {
  int found = 0, expected = 0;
  double worst_mm = 0;
};

// Localises the objects of a scene in its simulated image and matches them to the truth.
Measured LocalizeScene(const std::string& name) {
  const std::string rules = std::string(AEX_SOURCE_DIR) + "/rules/sensor_profiles.json";
  const ProfileKeys keys = *LoadProfileKeys(rules);
  const Scene scene =
      *LoadSceneFile(std::string(AEX_SOURCE_DIR) + "/scenes/" + name + ".json", keys);
  const World world = *World::Create(scene);
  const Profiles profiles = *Profiles::Load(rules, scene);
  SimCamera camera(&world, profiles, nullptr);
  auto frame = camera.Capture();
  EXPECT_TRUE(frame.ok());
  Result<Localization> loc = LocalizeObjects(*frame, scene.workspace.min().z());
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
