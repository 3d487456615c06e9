// Diagnosis and recovery through the engine: a block that a press pushes out of place (the
// scene's dislodge fault) is noticed by what sensing finds afterwards, seen again by the camera,
// explored again at its new pose, and reported moved; the old descriptors are superseded, none
// lost. An object that did not move keeps its model when its pose is doubted.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "explore.h"

namespace aex::exploration {
namespace {

using namespace aex::blackboard;
using testing::Explore;
using testing::Explored;
using testing::Scene;

TEST(RecoveryTest, ABlockPushedOutOfPlaceIsFoundMovedAndModelledAtItsNewPose) {
  aex::testing::TempDir dir;
  nlohmann::json scene = Scene("experiment-6.json");
  // Pressing block_a harder than 2 N moves it 12 mm in x and 8 mm in y (the wrist's compliance
  // press does, early in the exploration).
  scene["faults"] = {{{"object", "block_a"},
                      {"mode", "dislodge"},
                      {"force_n", 2.0},
                      {"shift_m", {0.012, 0.008, 0}}}};
  Explored run = Explore(scene, dir);
  ASSERT_TRUE(run.report.is_object());
  const nlohmann::json* moved = nullptr;
  for (const auto& o : run.report["objects"]) {
    if (o["truth"]["id"] == "block_a") {
      moved = &o;
    } else {  // the others stay where they were, and are not said to have moved
      EXPECT_FALSE(o.contains("moved")) << o["truth"]["id"];
    }
  }
  ASSERT_NE(moved, nullptr);
  const nlohmann::json& m = *moved;
  ASSERT_TRUE(m.contains("moved")) << m.dump();
  // The shift as the camera measured it, within a millimetre of the truth's.
  EXPECT_NEAR(m["moved"]["shift_mm"][0].get<double>(), 12.0, 1.0);
  EXPECT_NEAR(m["moved"]["shift_mm"][1].get<double>(), 8.0, 1.0);
  EXPECT_EQ(m["truth"]["moved_mm"][0].get<double>(), 12.0);
  EXPECT_NE(m["moved"]["detected"].get<std::string>().find("outside"), std::string::npos);
  // The model at the new pose: the block's 6 / 8 / 3, vertices within 2 mm of where it is now.
  EXPECT_EQ(m["category"], "convex");
  EXPECT_EQ(m["features"]["surfaces"], 6);
  EXPECT_EQ(m["features"]["vertices"], 8);
  EXPECT_EQ(m["features"]["parallel_pairs"], 3);
  EXPECT_LE(m["truth"]["errors"]["vertex_mm_rms"].get<double>(), 2.0);
  EXPECT_GE(m["truth"]["errors"]["volume_iou"].get<double>(), 0.9);
  EXPECT_TRUE(run.report["missed_truth_objects"].empty());

  // On the blackboard: the old entity's descriptors all superseded (kept, not deleted), the
  // stiffness the moving press read not carried over (the block is pressed again, and is
  // rigid), and the decision that saw it again says what was detected.
  const Snapshot s = run.engine->snapshot();
  const EntityId old_entity = m["moved"]["from_entity"].get<EntityId>();
  EXPECT_TRUE(s->Descriptors(old_entity).empty());
  EXPECT_FALSE(s->Descriptors(old_entity, false).empty());
  for (EntityId surface : s->Children(old_entity, EntityKind::kSurface))
    EXPECT_TRUE(s->Descriptors(surface).empty());
  EXPECT_EQ(run.report["actions"]["by_knowledge_source"]["force.compliance"], 4);
  EXPECT_EQ(run.report["actions"]["by_knowledge_source"]["vision.check_pose"], 1);
  bool logged = false;
  for (size_t id = 1; id <= s->decision_count(); ++id) {
    const Decision* d = s->decision(static_cast<DecisionId>(id));
    if (d->knowledge_source != "vision.check_pose") continue;
    logged = d->explanation_json.find("its pose is in doubt: points measured on surface") !=
             std::string::npos;
  }
  EXPECT_TRUE(logged);
}

// The concave step block of experiment 3 contradicts its convex model after its edges are
// traced: the doubt is raised, the camera sees it where it was, the doubt is rejected and the
// model is the one it would have been.
TEST(RecoveryTest, AnObjectThatDidNotMoveIsSeenWhereItWasAndKeepsItsModel) {
  aex::testing::TempDir dir;
  Explored run = Explore(Scene("experiment-3.json"), dir);
  ASSERT_TRUE(run.report.is_object());
  ASSERT_EQ(run.report["objects"].size(), 1u);
  const nlohmann::json& o = run.report["objects"][0];
  EXPECT_FALSE(o.contains("moved"));
  EXPECT_EQ(o["category"], "concave");
  EXPECT_EQ(o["features"]["surfaces"], 9);
  EXPECT_EQ(o["features"]["vertices"], 14);
  EXPECT_LE(o["truth"]["errors"]["vertex_mm_rms"].get<double>(), 2.0);
  const Snapshot s = run.engine->snapshot();
  int checks = 0;
  for (EntityId e : s->EntitiesOfKind(EntityKind::kObject)) {
    for (const Descriptor* d : s->History(e, "object.pose_doubt")) {
      ++checks;
      EXPECT_EQ(d->status, DescriptorStatus::kRejected);
    }
    for (const Descriptor* d : s->History(e, "object.pose_check")) {
      const auto check = nlohmann::json::parse(std::get<JsonText>(d->value).text);
      EXPECT_FALSE(check["moved"].get<bool>());
      EXPECT_LT(std::hypot(check["shift_m"][0].get<double>(), check["shift_m"][1].get<double>()),
                0.001);
    }
  }
  EXPECT_GE(checks, 1);
  EXPECT_EQ(run.report["actions"]["by_knowledge_source"]["vision.check_pose"], checks);
}

}  // namespace
}  // namespace aex::exploration
