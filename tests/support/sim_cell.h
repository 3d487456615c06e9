// A simulated cell for the tests of knowledge sources: a scene from scenes/ (or JSON), its devices,
// and an in-memory blackboard with the rules' descriptors and the workspace posted, on which a
// knowledge source runs as the scheduler would run it (one action per run).
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "blackboard/blackboard.h"
#include "drivers/sim/workcell.h"
#include "knowledge_sources/knowledge_source.h"
#include "rules/rulebook.h"

namespace aex::testing {

// The knowledge sources a plugin's Add function makes, by name.
struct SourceList {
  explicit SourceList(void (*add)(knowledge_sources::KnowledgeSourceList*)) { add(&list); }
  knowledge_sources::KnowledgeSource& operator[](const std::string& name) {
    for (auto& ks : list) {
      if (ks->spec().name == name) return *ks;
    }
    ADD_FAILURE() << "no knowledge source " << name;
    return *list.front();
  }
  knowledge_sources::KnowledgeSourceList list;
};

inline const std::string kSourceDir = AEX_SOURCE_DIR;

inline rules::Rulebook ProjectRules() {
  return *rules::Rulebook::LoadDirectory(kSourceDir + "/rules");
}

struct SimCell {
  // `scene_text` is a scene's JSON; `name` names it in messages.
  SimCell(const std::string& scene_text, const std::string& name) {
    const std::string profiles_path = kSourceDir + "/rules/sensor_profiles.json";
    Result<drivers::sim::Scene> s =
        drivers::sim::ParseScene(scene_text, name, *drivers::sim::LoadProfileKeys(profiles_path));
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    cell = std::move(*drivers::sim::Workcell::Open(*s, profiles_path));
    scene = cell->scene;
    world = cell->world.get();
    laser = cell->laser.get();
    arm = cell->arm.get();
    devices.arm = cell->arm.get();
    devices.camera = cell->camera.get();
    devices.range = cell->laser.get();
    devices.tactile = cell->pad.get();
    devices.force = cell->wrist.get();

    blackboard::BlackboardOptions options;
    EXPECT_TRUE(ProjectRules().RegisterDescriptors(&options.registry).ok());
    bb = blackboard::Blackboard::OpenInMemory(std::move(options));
    session = *bb->StartSession(name);
    blackboard::ActionId setup = *bb->BeginAction({session, "operator.workspace", "none", 0});
    blackboard::ActionBatch ws;
    blackboard::EntityRef bounds = ws.NewEntity(blackboard::EntityKind::kWorkspace, {}, "cell");
    ws.PostDescriptor(bounds, "workspace.bounds", scene.workspace);
    workspace = bb->Commit(setup, std::move(ws))->entities[0];
  }

  // scenes/<file>.
  static std::unique_ptr<SimCell> FromSceneFile(const std::string& file) {
    std::ifstream in(kSourceDir + "/scenes/" + file);
    std::stringstream text;
    text << in.rdbuf();
    return std::make_unique<SimCell>(text.str(), file);
  }

  struct Outcome {
    bool failed = false;
    std::string reason;
    blackboard::ActionId action = 0;
    size_t descriptors = 0;
    double robot_time_s = 0;
  };
  // Runs `ks` on `target` and commits the result as one action.
  Outcome RunOn(knowledge_sources::KnowledgeSource& ks, blackboard::EntityId target) {
    Outcome out;
    out.action = *bb->BeginAction({session, ks.spec().name, ks.spec().sensor, target});
    blackboard::ActionBatch batch;
    ks.Run(target, *bb->snapshot(), devices, &batch);
    out.failed = batch.failed();
    out.reason = batch.reason();
    out.descriptors = batch.posts().size();
    out.robot_time_s = batch.robot_time_s();
    Result<blackboard::CommitReceipt> c = bb->Commit(out.action, std::move(batch));
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    return out;
  }

  blackboard::Snapshot snapshot() const { return bb->snapshot(); }

  // Posts an object by hand, as a look at the cell would have found it, in one action of its
  // own; `position` and `box` may be left out (a target with nothing known).
  // `sensor` is the one the posts name as theirs ("vision": as the camera's look).
  blackboard::EntityId PostObject(const std::string& label,
                                  std::optional<geometry::Vec3> position = {},
                                  std::optional<geometry::Box3> box = {},
                                  const std::string& sensor = "none") {
    const blackboard::ActionId a = *bb->BeginAction(
        {session, sensor == "none" ? "operator.objects" : sensor + ".localize_objects", sensor,
         workspace});
    blackboard::ActionBatch batch;
    blackboard::EntityRef o = batch.NewEntity(blackboard::EntityKind::kObject, workspace, label);
    if (position) batch.PostDescriptor(o, "object.position", *position);
    if (box) batch.PostDescriptor(o, "object.bbox", *box);
    return bb->Commit(a, std::move(batch))->entities[0];
  }

  std::unique_ptr<drivers::sim::Workcell> cell;
  // Shorthands into the cell.
  drivers::sim::Scene scene;
  drivers::sim::World* world = nullptr;
  drivers::sim::SimArm* arm = nullptr;
  drivers::sim::SimRange* laser = nullptr;
  knowledge_sources::Devices devices;
  std::unique_ptr<blackboard::Blackboard> bb;
  blackboard::SessionId session = 0;
  blackboard::EntityId workspace = 0;
};

}  // namespace aex::testing
