// The vision knowledge source on the simulated cell, without loading its plugin: scene 6's four
// objects are found, each at its true position; a failed camera fails the action as a sensor
// fault.
#include <gtest/gtest.h>

#include "drivers/sim/scene.h"
#include "knowledge_sources/vision/sources.h"
#include "support/sim_cell.h"

namespace aex::knowledge_sources::vision {
namespace {

using namespace aex::blackboard;
using aex::testing::SimCell;
using geometry::Vec3;

struct Sources : aex::testing::SourceList {
  Sources() : SourceList(AddVisionSources) {}
};

TEST(LocalizeObjectsSourceTest, FindsEveryObjectOfScene6AtItsPosition) {
  auto cell = SimCell::FromSceneFile("experiment-6.json");
  Sources ks;
  KnowledgeSource& look = ks["vision.localize_objects"];
  ASSERT_EQ(look.Targets(*cell->snapshot()), std::vector<EntityId>{cell->workspace});
  const SimCell::Outcome r = cell->RunOn(look, cell->workspace);
  ASSERT_FALSE(r.failed) << r.reason;
  const Snapshot s = cell->snapshot();
  EXPECT_EQ(std::get<int64_t>(s->Current(cell->workspace, "workspace.object_count")->value), 4);
  const std::vector<EntityId> objects = s->EntitiesOfKind(EntityKind::kObject);
  ASSERT_EQ(objects.size(), 4u);
  for (const drivers::sim::SceneObject& o : cell->scene.objects) {
    const Vec3 truth = drivers::sim::GroundTruth(o)->centroid;
    double nearest = 1e9;
    for (EntityId e : objects) {
      const Vec3 p = std::get<Vec3>(s->Current(e, "object.position")->value);
      nearest = std::min(nearest, (p - truth).head<2>().norm());
    }
    // Seen from above, the region is where the top appears in perspective: within two of the
    // 5 mm standard deviations the source posts (7-8 mm for these blocks).
    EXPECT_LT(nearest, 0.010) << o.id;
  }
  // The image and its thresholded image are kept with the action.
  EXPECT_EQ(s->ObservationsOf(r.action).size(), 2u);
  EXPECT_TRUE(look.Targets(*s).empty());  // looked: nothing left to do
}

// Blocks 5 mm from the table's edges, where the floor beyond (as dark as a shadow) touches
// their images: each is found, and nothing is found along the edge itself.
TEST(LocalizeObjectsSourceTest, ObjectsAtTheTablesEdgeAreFound) {
  SimCell cell(R"({"format": "aex-scene/1", "name": "edges",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [
      {"id": "west", "shape": {"type": "box", "size": [0.04, 0.04, 0.08]},
       "pose": {"position": [0.025, 0.15, 0], "rpy_deg": [0, 0, 0]}},
      {"id": "north", "shape": {"type": "box", "size": [0.05, 0.03, 0.03]},
       "pose": {"position": [0.15, 0.285, 0], "rpy_deg": [0, 0, 0]}},
      {"id": "corner", "shape": {"type": "box", "size": [0.03, 0.03, 0.05]},
       "pose": {"position": [0.285, 0.02, 0], "rpy_deg": [0, 0, 0]}}]})",
               "edges");
  Sources ks;
  const SimCell::Outcome r = cell.RunOn(ks["vision.localize_objects"], cell.workspace);
  ASSERT_FALSE(r.failed) << r.reason;
  const Snapshot s = cell.snapshot();
  const std::vector<EntityId> objects = s->EntitiesOfKind(EntityKind::kObject);
  ASSERT_EQ(objects.size(), 3u);
  for (const drivers::sim::SceneObject& o : cell.scene.objects) {
    const Vec3 truth = drivers::sim::GroundTruth(o)->centroid;
    double nearest = 1e9;
    for (EntityId e : objects) {
      nearest = std::min(
          nearest,
          (std::get<Vec3>(s->Current(e, "object.position")->value) - truth).head<2>().norm());
    }
    EXPECT_LT(nearest, 0.015) << o.id;
  }
}

TEST(LocalizeObjectsSourceTest, ACellWithoutACameraIsASensorFault) {
  auto cell = SimCell::FromSceneFile("experiment-1.json");
  Sources ks;
  cell->devices.camera = nullptr;
  ActionBatch batch;
  ks["vision.localize_objects"].Run(cell->workspace, *cell->snapshot(), cell->devices, &batch);
  EXPECT_TRUE(batch.failed());
  EXPECT_EQ(batch.failure(), FailureKind::kSensorFault);
  EXPECT_EQ(batch.reason(), "sensor failed: no camera in this cell");
}

}  // namespace
}  // namespace aex::knowledge_sources::vision
