// The vision knowledge source on the simulated cell, without loading its plugin: scene 6's four
// objects are found, each at its true position; a failed camera fails the action as a sensor
// fault. An object whose pose is in doubt is seen again: where it was, moved, or gone.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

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

// The objects one look at the cell finds.
std::vector<EntityId> Look(SimCell* cell) {
  Sources ks;
  const SimCell::Outcome r = cell->RunOn(ks["vision.localize_objects"], cell->workspace);
  EXPECT_FALSE(r.failed) << r.reason;
  return cell->snapshot()->EntitiesOfKind(EntityKind::kObject);
}

// A 30 mm block 10 mm from a thin L: the block's shadow falls across the gap onto the L. The
// shadow is left out, so the block's box keeps to the block (within 2 mm of its true sides)
// instead of reaching over to the L, and the L's box to the L.
TEST(LocalizeObjectsSourceTest, AShadowDoesNotJoinABlockToTheThinObjectBesideIt) {
  const nlohmann::json ell = {{0, 0},         {0.05, 0},      {0.05, 0.014},
                              {0.014, 0.014}, {0.014, 0.045}, {0, 0.045}};
  const nlohmann::json scene = {
      {"format", "aex-scene/1"},
      {"name", "ell-beside-block"},
      {"workspace", {{"min", {0, 0, 0}}, {"max", {0.305, 0.305, 0.2}}}},
      {"objects",
       {{{"id", "ell"},
         {"shape", {{"type", "prism"}, {"polygon", ell}, {"height", 0.003}}},
         {"pose", {{"position", {0.10, 0.12, 0}}, {"rpy_deg", {0, 0, 0}}}}},
        {{"id", "block"},
         {"shape", {{"type", "box"}, {"size", {0.03, 0.04, 0.03}}}},
         {"pose", {{"position", {0.175, 0.14, 0}}, {"rpy_deg", {0, 0, 0}}}}}}}};
  SimCell cell(scene.dump(), "ell-beside-block");
  const std::vector<EntityId> objects = Look(&cell);
  ASSERT_EQ(objects.size(), 2u);
  const Snapshot s = cell.snapshot();
  for (EntityId e : objects) {
    const geometry::Box3& box = std::get<geometry::Box3>(s->Current(e, "object.bbox")->value);
    if (box.Center().x() > 0.15) {  // the block: x 0.16 to 0.19, y 0.12 to 0.16
      EXPECT_NEAR(box.min().x(), 0.16, 0.002);
      EXPECT_NEAR(box.max().x(), 0.19, 0.003);
    } else {  // the L: x 0.10 to 0.15, y 0.12 to 0.165
      EXPECT_NEAR(box.min().x(), 0.10, 0.003);
      EXPECT_NEAR(box.max().x(), 0.15, 0.003);
      EXPECT_NEAR(box.max().y(), 0.165, 0.003);
    }
  }
}

// A block darker than the table (albedo 0.1 on a table of 0.3) is a dark patch of its own, not
// a shadow: found, its box around its footprint within 2 mm (with its own shadow, as dark as it: a
// few millimetres more), not joined to the bright block 40 mm away.
TEST(LocalizeObjectsSourceTest, ADarkObjectOnItsOwnIsFound) {
  const auto box = [](const std::string& id, double x, double albedo) {
    return nlohmann::json{{"id", id},
                          {"albedo", albedo},
                          {"shape", {{"type", "box"}, {"size", {0.03, 0.03, 0.02}}}},
                          {"pose", {{"position", {x, 0.15, 0}}, {"rpy_deg", {0, 0, 0}}}}};
  };
  const nlohmann::json scene = {{"format", "aex-scene/1"},
                                {"name", "dark-block"},
                                {"workspace", {{"min", {0, 0, 0}}, {"max", {0.305, 0.305, 0.2}}}},
                                {"objects", {box("dark", 0.09, 0.1), box("bright", 0.16, 0.8)}}};
  SimCell cell(scene.dump(), "dark-block");
  const std::vector<EntityId> objects = Look(&cell);
  ASSERT_EQ(objects.size(), 2u);
  const Snapshot s = cell.snapshot();
  int dark = 0;
  for (EntityId e : objects) {
    const geometry::Box3& b = std::get<geometry::Box3>(s->Current(e, "object.bbox")->value);
    if (b.Center().x() > 0.125) continue;
    ++dark;
    EXPECT_LE(b.min().x(), 0.077);
    EXPECT_GE(b.max().x(), 0.103);
    EXPECT_LT(b.Size().x(), 0.045);
    EXPECT_LT(b.max().x(), 0.13);
  }
  EXPECT_EQ(dark, 1);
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

// A doubt about an object's pose, posted by hand as the data integration would, with the
// wrist's stiffness measured on it: by a contact before the doubt's (`suspect` false) or by one
// of the doubt's contacts (true: the press that may have moved it).
void Doubt(SimCell* cell, EntityId object, const std::string& detected, bool suspect = false) {
  const ActionId a = *cell->bb->BeginAction({cell->session, "integration.fuse", "none", object});
  ActionBatch batch;
  if (cell->snapshot()->Current(object, "object.compliance") == nullptr)
    batch.PostDescriptor(object, "object.compliance", 250000.0);
  const nlohmann::json contacts = suspect ? nlohmann::json::array({a}) : nlohmann::json::array({2});
  batch.PostDescriptor(
      object, "object.pose_doubt",
      JsonText{nlohmann::json{{"detected", detected}, {"contacts", contacts}}.dump()});
  ASSERT_TRUE(cell->bb->Commit(a, std::move(batch)).ok());
}

// Scene 6 looked at; the entity nearest block_a (scene object 0).
EntityId LookAndFindBlockA(SimCell* cell, Sources* ks) {
  EXPECT_FALSE(cell->RunOn((*ks)["vision.localize_objects"], cell->workspace).failed);
  const Vec3 truth = drivers::sim::GroundTruth(cell->scene.objects[0])->centroid;
  EntityId best = 0;
  double best_d = 1e9;
  for (EntityId e : cell->snapshot()->EntitiesOfKind(EntityKind::kObject)) {
    const Vec3 p = std::get<Vec3>(cell->snapshot()->Current(e, "object.position")->value);
    if ((p - truth).head<2>().norm() < best_d) best_d = (p - truth).head<2>().norm(), best = e;
  }
  return best;
}

TEST(CheckPoseSourceTest, AStillObjectIsSeenWhereItWasAndTheDoubtRejected) {
  auto cell = SimCell::FromSceneFile("experiment-6.json");
  Sources ks;
  KnowledgeSource& check = ks["vision.check_pose"];
  const EntityId block = LookAndFindBlockA(cell.get(), &ks);
  EXPECT_TRUE(check.Targets(*cell->snapshot()).empty());  // nothing in doubt
  Doubt(cell.get(), block, "points lie 5.0 mm outside surface 9's plane");
  ASSERT_EQ(check.Targets(*cell->snapshot()), std::vector<EntityId>{block});
  EXPECT_NE(check.Why(*cell->snapshot(), block).find("its pose is in doubt: points lie 5.0 mm"),
            std::string::npos);
  const SimCell::Outcome r = cell->RunOn(check, block);
  ASSERT_FALSE(r.failed) << r.reason;
  const Snapshot s = cell->snapshot();
  const auto c =
      nlohmann::json::parse(std::get<JsonText>(s->Current(block, "object.pose_check")->value).text);
  EXPECT_FALSE(c["moved"].get<bool>());
  // Two images of a still object: the same centroid within a fraction of a millimetre (the
  // source calls more than 2 mm a move).
  EXPECT_LT(std::hypot(c["shift_m"][0].get<double>(), c["shift_m"][1].get<double>()), 0.0005);
  EXPECT_EQ(s->History(block, "object.pose_doubt").back()->status, DescriptorStatus::kRejected);
  EXPECT_TRUE(check.Targets(*s).empty());
  EXPECT_EQ(s->EntitiesOfKind(EntityKind::kObject).size(), 4u);
}

TEST(CheckPoseSourceTest, AMovedObjectIsANewEntityAtItsNewPositionAndTheOldOneIsSuperseded) {
  auto cell = SimCell::FromSceneFile("experiment-6.json");
  Sources ks;
  KnowledgeSource& check = ks["vision.check_pose"];
  const EntityId block = LookAndFindBlockA(cell.get(), &ks);
  const Vec3 was = std::get<Vec3>(cell->snapshot()->Current(block, "object.position")->value);
  cell->world->Shift(0, Vec3(0.006, -0.004, 0));
  Doubt(cell.get(), block, "points lie 6.0 mm outside the object's box");
  const SimCell::Outcome r = cell->RunOn(check, block);
  ASSERT_FALSE(r.failed) << r.reason;
  const Snapshot s = cell->snapshot();
  EXPECT_TRUE(s->Descriptors(block).empty());  // all superseded, none deleted
  EXPECT_EQ(s->History(block, "object.position").back()->status, DescriptorStatus::kSuperseded);
  const std::vector<EntityId> objects = s->EntitiesOfKind(EntityKind::kObject);
  ASSERT_EQ(objects.size(), 5u);
  const EntityId moved = objects.back();
  EXPECT_EQ(s->entity(moved)->label, s->entity(block)->label);
  const Vec3 now = std::get<Vec3>(s->Current(moved, "object.position")->value);
  EXPECT_NEAR(now.x() - was.x(), 0.006, 0.0005);
  EXPECT_NEAR(now.y() - was.y(), -0.004, 0.0005);
  ASSERT_NE(s->Current(moved, "object.bbox"), nullptr);
  // The stiffness does not depend on where it stands: kept, the block is not pressed again.
  EXPECT_EQ(std::get<double>(s->Current(moved, "object.compliance")->value), 250000.0);
  const auto c =
      nlohmann::json::parse(std::get<JsonText>(s->Current(moved, "object.pose_check")->value).text);
  EXPECT_TRUE(c["moved"].get<bool>());
  EXPECT_EQ(c["from"].get<EntityId>(), block);
  EXPECT_EQ(c["doubt"]["detected"], "points lie 6.0 mm outside the object's box");
  EXPECT_TRUE(check.Targets(*s).empty());
}

// What the press that may have moved the object read is no stiffness of it: not carried over.
TEST(CheckPoseSourceTest, AStiffnessReadByASuspectContactIsNotCarriedOver) {
  auto cell = SimCell::FromSceneFile("experiment-6.json");
  Sources ks;
  const EntityId block = LookAndFindBlockA(cell.get(), &ks);
  cell->world->Shift(0, Vec3(0.006, -0.004, 0));
  Doubt(cell.get(), block, "points lie 6.0 mm outside the object's box", /*suspect=*/true);
  ASSERT_FALSE(cell->RunOn(ks["vision.check_pose"], block).failed);
  const Snapshot s = cell->snapshot();
  const EntityId moved = s->EntitiesOfKind(EntityKind::kObject).back();
  ASSERT_NE(moved, block);
  EXPECT_EQ(s->Current(moved, "object.compliance"), nullptr);
}

TEST(CheckPoseSourceTest, AnObjectGoneFromWhereItWasFailsTheCheckAndWritesNothing) {
  auto cell = SimCell::FromSceneFile("experiment-6.json");
  Sources ks;
  const EntityId block = LookAndFindBlockA(cell.get(), &ks);
  cell->world->Shift(0, Vec3(0.0, 0.3, 0));  // off the table
  Doubt(cell.get(), block, "no contact where its top was");
  const size_t before = cell->snapshot()->Descriptors(block).size();
  const SimCell::Outcome r = cell->RunOn(ks["vision.check_pose"], block);
  EXPECT_TRUE(r.failed);
  EXPECT_EQ(r.reason, "the camera sees no object of its shape within 40.0 mm of where it was");
  EXPECT_EQ(r.descriptors, 0u);
  EXPECT_EQ(cell->snapshot()->Descriptors(block).size(), before);
}

}  // namespace
}  // namespace aex::knowledge_sources::vision
