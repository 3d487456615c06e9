// Helpers shared by the blackboard tests: a small hand-made cell (workspace, one object, one
// surface) written through ordinary actions.
#pragma once

#include <gtest/gtest.h>

#include "blackboard/blackboard.h"

namespace aex::blackboard::testing {

struct Cell {
  SessionId session = 0;
  EntityId workspace = 0;
  EntityId object = 0;
  EntityId surface = 0;
  DescriptorId plane = 0;  // the surface's first plane estimate
};

inline geometry::Plane PlaneZ(double offset) { return *geometry::Plane::Create({0, 0, 1}, offset); }

// Runs one action that commits `batch`; fails the test on error.
inline CommitReceipt RunAction(Blackboard& bb, SessionId session, const std::string& ks,
                               const std::string& sensor, EntityId target, ActionBatch batch) {
  Result<ActionId> a = bb.BeginAction({session, ks, sensor, target});
  EXPECT_TRUE(a.ok()) << a.status().ToString();
  Result<CommitReceipt> r = bb.Commit(*a, std::move(batch));
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return r.ok() ? *r : CommitReceipt{};
}

inline Cell MakeCell(Blackboard& bb) {
  Cell c;
  c.session = *bb.StartSession("test");
  ActionBatch b;
  EntityRef ws = b.NewEntity(EntityKind::kWorkspace, {}, "cell");
  EntityRef obj = b.NewEntity(EntityKind::kObject, ws, "o1");
  EntityRef surf = b.NewEntity(EntityKind::kSurface, obj, "top");
  b.PostDescriptor(obj, "object.position", geometry::Vec3(0.1, 0.1, 0.0));
  b.PostDescriptor(surf, "surface.plane", PlaneZ(0.05));
  CommitReceipt r = RunAction(bb, c.session, "test.setup", "vision", 0, std::move(b));
  c.workspace = r.entities.at(0);
  c.object = r.entities.at(1);
  c.surface = r.entities.at(2);
  c.plane = r.descriptors.at(1);
  return c;
}

}  // namespace aex::blackboard::testing
