#include "daemon/demo.h"

namespace aex::daemon {

using namespace aex::blackboard;
using geometry::Box3;
using geometry::Vec3;

namespace {

// Starts an action as the operator's choice, recording the decision with it.
Result<ActionId> Begin(Blackboard& bb, SessionId session, const char* ks, const char* sensor,
                       EntityId target) {
  Result<ActionId> a = bb.BeginAction(ActionStart{session, ks, sensor, target});
  if (!a.ok()) return a;
  Decision d;
  d.session = session;
  d.chooser = "operator";
  d.knowledge_source = ks;
  d.target = target;
  d.action = *a;
  d.explanation_json = R"({"why": "the demo's fixed order of steps"})";
  Result<DecisionId> id = bb.RecordDecision(d);
  if (!id.ok()) return id.status();
  return a;
}

}  // namespace

Status WriteDemoWorkspace(Blackboard& bb) {
  Result<SessionId> session = bb.StartSession("demo", R"({"source": "hand-made"})");
  if (!session.ok()) return session.status();

  // 1. The operator gives the workspace: one square foot of table, 0.2 m high.
  Result<ActionId> a1 = Begin(bb, *session, "operator.workspace", "none", 0);
  if (!a1.ok()) return a1.status();
  ActionBatch setup;
  EntityRef ws = setup.NewEntity(EntityKind::kWorkspace, {}, "workcell");
  PostOptions given = PostOptions::WithStatus(DescriptorStatus::kVerified);
  given.uncertainty.confidence = 1.0;
  setup.PostDescriptor(ws, "workspace.bounds", Box3(Vec3(0, 0, 0), Vec3(0.305, 0.305, 0.20)),
                       given);
  Result<CommitReceipt> r1 = bb.Commit(*a1, std::move(setup));
  if (!r1.ok()) return r1.status();
  const EntityId workspace = r1->entities[0];

  // 2. A look from above: one object, its position on the table and its 2-D box.
  Result<ActionId> a2 = Begin(bb, *session, "demo.localize_objects", "vision", workspace);
  if (!a2.ok()) return a2.status();
  ActionBatch look;
  look.set_robot_time_s(2.0);
  look.PostDescriptor(workspace, "workspace.object_count", int64_t{1});
  EntityRef block = look.NewEntity(EntityKind::kObject, workspace, "o1");
  // Seen from above: 2 mm in x and y, the height unknown until a range sensor looks.
  PostOptions seen;
  seen.uncertainty.covariance = {4e-6, 0, 0, 0, 4e-6, 0, 0, 0, 1e-2};
  look.PostDescriptor(block, "object.position", Vec3(0.125, 0.101, 0.0), seen);
  look.PostDescriptor(block, "object.bbox", Box3(Vec3(0.09, 0.07, 0.0), Vec3(0.16, 0.13, 0.0)));
  Observation image;
  image.info.kind = "image";
  image.info.encoding = "pgm";
  image.info.meta_json = R"({"width": 4, "height": 2, "note": "a tiny stand-in image"})";
  const std::string pgm = "P5 4 2 255\n";
  image.data.assign(pgm.begin(), pgm.end());
  for (uint8_t px : {77, 77, 204, 204, 77, 204, 204, 77}) image.data.push_back(px);
  look.AddObservation(std::move(image));
  Result<CommitReceipt> r2 = bb.Commit(*a2, std::move(look));
  if (!r2.ok()) return r2.status();
  const EntityId object = r2->entities[0];

  // 3. The top face, measured once...
  Result<ActionId> a3 = Begin(bb, *session, "demo.surface_normal", "range", object);
  if (!a3.ok()) return a3.status();
  ActionBatch first;
  first.set_robot_time_s(9.5);
  EntityRef top = first.NewEntity(EntityKind::kSurface, object, "top");
  Result<geometry::Plane> p1 = geometry::Plane::Create(Vec3(0.01, -0.02, 1.0), 0.0498);
  if (!p1.ok()) return p1.status();
  first.PostDescriptor(top, "surface.plane", *p1);
  Result<CommitReceipt> r3 = bb.Commit(*a3, std::move(first));
  if (!r3.ok()) return r3.status();

  // 4. ... and again, closer: the new estimate supersedes the first and is verified.
  Result<ActionId> a4 = Begin(bb, *session, "demo.surface_normal", "range", r3->entities[0]);
  if (!a4.ok()) return a4.status();
  ActionBatch second;
  second.set_robot_time_s(8.0);
  Result<geometry::Plane> p2 = geometry::Plane::Create(Vec3(0.0, 0.0, 1.0), 0.0500);
  if (!p2.ok()) return p2.status();
  PostOptions better = PostOptions::Superseding(r3->descriptors[0]);
  better.status = DescriptorStatus::kVerified;
  better.uncertainty.confidence = 0.95;
  second.PostDescriptor(r3->entities[0], "surface.plane", *p2, better);
  Result<CommitReceipt> r4 = bb.Commit(*a4, std::move(second));
  if (!r4.ok()) return r4.status();

  // 5. A reach that fails leaves its reason and no descriptors.
  Result<ActionId> a5 = Begin(bb, *session, "demo.surface_normal", "range", object);
  if (!a5.ok()) return a5.status();
  ActionBatch miss;
  miss.Fail(FailureKind::kNoReading,
            "out of range: the face is 95 mm from the sensor, beyond its 80 mm range");
  return bb.Commit(*a5, std::move(miss)).status();
}

}  // namespace aex::daemon
