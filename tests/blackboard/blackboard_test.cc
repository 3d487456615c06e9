#include "blackboard/blackboard.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "blackboard/memory_store.h"
#include "fixtures.h"

namespace aex::blackboard {
namespace {

using geometry::Vec3;
using testing::Cell;
using testing::MakeCell;
using testing::PlaneZ;
using testing::RunAction;

TEST(BlackboardTest, ANewEstimateSupersedesTheOldOneWithoutOverwritingIt) {
  auto bb = Blackboard::OpenInMemory();
  Cell cell = MakeCell(*bb);

  // When a second range measurement of the top face supersedes the first,
  ActionBatch b;
  b.PostDescriptor(cell.surface, "surface.plane", PlaneZ(0.051),
                   PostOptions::Superseding(cell.plane));
  CommitReceipt r =
      RunAction(*bb, cell.session, "range.surface_normal", "range", cell.surface, std::move(b));

  // then the current plane is the new one, the old one is kept as superseded,
  Snapshot s = bb->snapshot();
  const Descriptor* now = s->Current(cell.surface, "surface.plane");
  ASSERT_NE(now, nullptr);
  EXPECT_EQ(now->id, r.descriptors[0]);
  EXPECT_DOUBLE_EQ(std::get<geometry::Plane>(now->value).offset(), 0.051);
  EXPECT_EQ(now->supersedes, cell.plane);
  EXPECT_EQ(now->provenance.knowledge_source, "range.surface_normal");
  EXPECT_EQ(now->provenance.sensor, "range");
  const Descriptor* old = s->descriptor(cell.plane);
  EXPECT_EQ(old->status, DescriptorStatus::kSuperseded);
  EXPECT_DOUBLE_EQ(std::get<geometry::Plane>(old->value).offset(), 0.05);
  // and the history has both, oldest first, with the status change recorded.
  ASSERT_EQ(s->History(cell.surface, "surface.plane").size(), 2u);
  EXPECT_EQ(s->Descriptors(cell.surface).size(), 1u);
  auto changes = s->StatusHistory(cell.plane);
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].status, DescriptorStatus::kSuperseded);
  EXPECT_EQ(changes[0].reason, "superseded by descriptor " + std::to_string(r.descriptors[0]));
}

TEST(BlackboardTest, StatusChangesFollowTheLifeCycle) {
  auto bb = Blackboard::OpenInMemory();
  Cell cell = MakeCell(*bb);

  // A hypothesis can be verified...
  ActionBatch verify;
  verify.ChangeStatus(cell.plane, DescriptorStatus::kVerified, "range verified it");
  RunAction(*bb, cell.session, "range.verify_surface", "range", cell.surface, std::move(verify));
  EXPECT_EQ(bb->snapshot()->descriptor(cell.plane)->status, DescriptorStatus::kVerified);

  // ...but a verified descriptor does not go back to hypothesized,
  Result<ActionId> a = bb->BeginAction({cell.session, "x.y", "range", cell.surface});
  ActionBatch back;
  back.ChangeStatus(cell.plane, DescriptorStatus::kHypothesized, "");
  Result<CommitReceipt> refused = bb->Commit(*a, std::move(back));
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(refused.status().message(),
            "action " + std::to_string(*a) + " (x.y): descriptor " + std::to_string(cell.plane) +
                " is verified and cannot become hypothesized (rejected and superseded are "
                "final; verified does not go back to hypothesized)");

  // ...and a rejected one stays rejected.
  ActionBatch reject;
  reject.ChangeStatus(cell.plane, DescriptorStatus::kRejected, "contradicted by touch");
  ASSERT_TRUE(bb->Commit(*a, std::move(reject)).ok());
  EXPECT_EQ(bb->snapshot()->Current(cell.surface, "surface.plane"), nullptr);
  Result<ActionId> a2 = bb->BeginAction({cell.session, "x.y", "range", cell.surface});
  ActionBatch again;
  again.ChangeStatus(cell.plane, DescriptorStatus::kVerified, "");
  EXPECT_FALSE(bb->Commit(*a2, std::move(again)).ok());
}

TEST(BlackboardTest, EveryChangeAppendsAnEventInSequence) {
  auto bb = Blackboard::OpenInMemory();
  Cell cell = MakeCell(*bb);
  ActionBatch b;
  b.PostDescriptor(cell.surface, "surface.plane", PlaneZ(0.049),
                   PostOptions::Superseding(cell.plane));
  Observation o;
  o.info.kind = "range_scan";
  o.info.encoding = "f64le";
  o.data = {1, 2, 3};
  b.AddObservation(std::move(o));
  RunAction(*bb, cell.session, "range.surface_normal", "range", cell.surface, std::move(b));

  Snapshot s = bb->snapshot();
  std::vector<Event> events = s->EventsSince(0);
  ASSERT_EQ(events.size(), s->event_count());
  for (size_t i = 0; i < events.size(); ++i) EXPECT_EQ(events[i].seq, static_cast<Seq>(i + 1));
  EXPECT_EQ(events.back().seq, s->last_seq());
  std::vector<std::string> kinds;
  for (const Event& e : events) kinds.push_back(Name(e.kind));
  const std::vector<std::string> expected = {
      "session_started",
      // the setup action
      "action_started", "entity_created", "entity_created", "entity_created", "descriptor_posted",
      "descriptor_posted", "action_finished",
      // the superseding action
      "action_started", "observation_stored", "descriptor_posted", "status_changed",
      "action_finished"};
  EXPECT_EQ(kinds, expected);
  // A client that saw up to seq 8 gets the rest.
  EXPECT_EQ(s->EventsSince(8).size(), 5u);
  EXPECT_EQ(s->EventsSince(8, 2).size(), 2u);
  EXPECT_TRUE(s->EventsSince(s->last_seq()).empty());
}

TEST(BlackboardTest, SnapshotsStayUnchangedWhileWritesGoOn) {
  auto bb = Blackboard::OpenInMemory();
  Cell cell = MakeCell(*bb);
  Snapshot before = bb->snapshot();

  ActionBatch b;
  b.PostDescriptor(cell.surface, "surface.plane", PlaneZ(0.06),
                   PostOptions::Superseding(cell.plane));
  EntityRef second = b.NewEntity(EntityKind::kSurface, cell.object, "side");
  b.PostDescriptor(second, "surface.plane", *geometry::Plane::Create({1, 0, 0}, 0.12));
  RunAction(*bb, cell.session, "range.surface_normal", "range", cell.object, std::move(b));

  // The old snapshot still shows the old world,
  EXPECT_EQ(before->entity_count(), 3u);
  EXPECT_EQ(before->descriptor(cell.plane)->status, DescriptorStatus::kHypothesized);
  EXPECT_EQ(before->Current(cell.surface, "surface.plane")->id, cell.plane);
  EXPECT_EQ(before->Children(cell.object).size(), 1u);
  // and a new one the new world.
  Snapshot after = bb->snapshot();
  EXPECT_EQ(after->entity_count(), 4u);
  EXPECT_EQ(after->Children(cell.object, EntityKind::kSurface).size(), 2u);
  EXPECT_NE(after->Current(cell.surface, "surface.plane")->id, cell.plane);
}

TEST(BlackboardTest, ReadersSeeOnlyWholeActionsWhileAWriterWorks) {
  auto bb = Blackboard::OpenInMemory();
  Cell cell = MakeCell(*bb);
  std::atomic<bool> done{false};
  std::atomic<int> inconsistent{0}, looks{0};
  std::thread reader([&] {
    while (!done.load()) {
      Snapshot s = bb->snapshot();
      // Every finished action's descriptors are all there, and nothing of a running one.
      for (size_t id = 1; id <= s->action_count(); ++id) {
        const Action* a = s->action(static_cast<ActionId>(id));
        const auto posted = static_cast<int64_t>(s->DescriptorsOf(a->id).size());
        if (a->state == ActionState::kRunning ? posted != 0 : posted != a->descriptor_count) {
          ++inconsistent;
        }
      }
      ++looks;
    }
  });
  // Let the reader look between writes even on a loaded machine (bounded waits only).
  auto let_reader_look = [&](int at_least) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (looks.load() < at_least && std::chrono::steady_clock::now() < until)
      std::this_thread::yield();
  };
  for (int i = 0; i < 200; ++i) {
    if (i % 20 == 0) let_reader_look(looks.load() + 1);
    ActionBatch b;
    EntityRef obj = b.NewEntity(EntityKind::kObject, cell.workspace, "o");
    for (int k = 0; k <= i % 5; ++k) {
      b.PostDescriptor(obj, "object.position", Vec3(0.01 * k, 0, 0));
    }
    RunAction(*bb, cell.session, "vision.localize_objects", "vision", cell.workspace, std::move(b));
  }
  done = true;
  reader.join();
  EXPECT_GE(looks.load(), 10);
  EXPECT_EQ(inconsistent.load(), 0);
  EXPECT_EQ(bb->snapshot()->action_count(), 201u);
}

TEST(BlackboardTest, ObservationsAreStoredWithTheirActionAndTraceable) {
  auto bb = Blackboard::OpenInMemory();
  Cell cell = MakeCell(*bb);
  ActionBatch b;
  Observation scan;
  scan.info.kind = "range_scan";
  scan.info.encoding = "f64le";
  scan.info.sensor_pose = geometry::Pose::Translation(Vec3(0.1, 0.1, 0.2));
  scan.data = {9, 8, 7, 6};
  b.AddObservation(std::move(scan));
  b.PostDescriptor(cell.object, "object.bbox", geometry::Box3(Vec3(0, 0, 0), Vec3(0.1, 0.1, 0.05)));
  CommitReceipt r =
      RunAction(*bb, cell.session, "range.bounding_box", "range", cell.object, std::move(b));

  // From the descriptor back to its raw data:
  Snapshot s = bb->snapshot();
  const Descriptor* box = s->Current(cell.object, "object.bbox");
  ASSERT_NE(box, nullptr);
  std::vector<ObservationId> obs = s->ObservationsOf(box->provenance.action);
  ASSERT_EQ(obs, r.observations);
  EXPECT_EQ(s->observation(obs[0])->sensor, "range");  // the action's sensor by default
  Result<Observation> data = bb->ReadObservation(obs[0]);
  ASSERT_TRUE(data.ok());
  EXPECT_EQ(data->data, (std::vector<uint8_t>{9, 8, 7, 6}));
  EXPECT_EQ(data->info.kind, "range_scan");
  EXPECT_EQ(bb->ReadObservation(99).status().code(), StatusCode::kNotFound);
}

class RefusedBatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    bb_ = Blackboard::OpenInMemory();
    cell_ = MakeCell(*bb_);
    action_ = *bb_->BeginAction({cell_.session, "range.surface_normal", "range", cell_.surface});
    before_ = bb_->snapshot();
  }
  // Commits `b`, expects it refused with `message`, and checks that nothing changed.
  void ExpectRefused(ActionBatch b, const std::string& message) {
    Result<CommitReceipt> r = bb_->Commit(action_, std::move(b));
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().message(), message);
    EXPECT_EQ(bb_->snapshot()->last_seq(), before_->last_seq());
    EXPECT_EQ(bb_->snapshot()->action(action_)->state, ActionState::kRunning);
  }
  std::string Act() const {
    return "action " + std::to_string(action_) + " (range.surface_normal)";
  }

  std::unique_ptr<Blackboard> bb_;
  Cell cell_;
  ActionId action_ = 0;
  Snapshot before_;
};

TEST_F(RefusedBatchTest, UnknownDescriptor) {
  ActionBatch b;
  b.PostDescriptor(cell_.surface, "surface.colour", std::string("red"));
  ExpectRefused(std::move(b), Act() +
                                  ", descriptor 'surface.colour': unknown descriptor; "
                                  "expected one registered from the rules (e.g. surface.plane)");
}

TEST_F(RefusedBatchTest, DescriptorOnTheWrongLevel) {
  ActionBatch b;
  b.PostDescriptor(cell_.object, "surface.plane", PlaneZ(0.0));
  ExpectRefused(std::move(b), Act() +
                                  ", descriptor 'surface.plane': describes a surface, but "
                                  "was posted on an object");
}

TEST_F(RefusedBatchTest, ValueOfTheWrongType) {
  ActionBatch b;
  b.PostDescriptor(cell_.surface, "surface.plane", Vec3(0, 0, 1));
  ExpectRefused(std::move(b), Act() +
                                  ", descriptor 'surface.plane': expected a plane value, "
                                  "got a point");
}

TEST_F(RefusedBatchTest, NonFiniteValueAndBadConfidence) {
  ActionBatch nan;
  nan.PostDescriptor(cell_.object, "object.position", Vec3(0, NAN, 0));
  ExpectRefused(std::move(nan),
                Act() + ", descriptor 'object.position': a point value is not finite");
  ActionBatch conf;
  PostOptions sure;
  sure.uncertainty.confidence = 1.5;
  conf.PostDescriptor(cell_.object, "object.position", Vec3(0, 0, 0), sure);
  ExpectRefused(std::move(conf), Act() +
                                     ", descriptor 'object.position': confidence 1.500000 is "
                                     "outside [0, 1]");
}

TEST_F(RefusedBatchTest, FailedRunWithDescriptors) {
  ActionBatch b;
  b.PostDescriptor(cell_.surface, "surface.plane", PlaneZ(0.0));
  b.Fail(FailureKind::kNoReading, "no return: the beam missed the face");
  ExpectRefused(std::move(b), Act() +
                                  " failed (no return: the beam missed the face) but "
                                  "carries 1 descriptor, 0 new entities and 0 status changes; a "
                                  "failed run writes none of them");
  // A failed run with only its observation is fine, and is kept.
  ActionBatch ok;
  ok.Fail(FailureKind::kNoReading, "no return: the beam missed the face");
  Observation o;
  o.info.kind = "range_scan";
  o.info.encoding = "f64le";
  ok.AddObservation(std::move(o));
  Result<CommitReceipt> r = bb_->Commit(action_, std::move(ok));
  ASSERT_TRUE(r.ok());
  const Action* a = bb_->snapshot()->action(action_);
  EXPECT_EQ(a->state, ActionState::kFailed);
  EXPECT_EQ(a->reason, "no return: the beam missed the face");
  EXPECT_EQ(a->failure, FailureKind::kNoReading);
  EXPECT_EQ(bb_->snapshot()->ObservationsOf(action_).size(), 1u);
}

TEST_F(RefusedBatchTest, AFailureWithoutAKind) {
  ActionBatch b;
  b.Fail(FailureKind::kNone, "it went wrong");
  ExpectRefused(std::move(b), Act() + " failed (it went wrong) without a failure kind; give one");
}

TEST_F(RefusedBatchTest, SupersedingSomethingElse) {
  ActionBatch other;
  other.PostDescriptor(cell_.object, "object.position", Vec3(0, 0, 0),
                       PostOptions::Superseding(cell_.plane));
  ExpectRefused(std::move(other), Act() + ", descriptor 'object.position': supersedes descriptor " +
                                      std::to_string(cell_.plane) +
                                      ", which is 'surface.plane' of entity " +
                                      std::to_string(cell_.surface) +
                                      "; an estimate supersedes one of the same name and entity");
  ActionBatch twice;
  twice.PostDescriptor(cell_.surface, "surface.plane", PlaneZ(0.1),
                       PostOptions::Superseding(cell_.plane));
  twice.PostDescriptor(cell_.surface, "surface.plane", PlaneZ(0.2),
                       PostOptions::Superseding(cell_.plane));
  ExpectRefused(std::move(twice), Act() + ", descriptor 'surface.plane': descriptor " +
                                      std::to_string(cell_.plane) +
                                      " is superseded or changed twice in one action");
}

TEST_F(RefusedBatchTest, EntityUnderTheWrongParent) {
  ActionBatch b;
  b.NewEntity(EntityKind::kEdge, cell_.object, "e1");
  ExpectRefused(std::move(b),
                Act() + ", new edge 'e1': its parent must be a surface, not an object");
  ActionBatch orphan;
  orphan.NewEntity(EntityKind::kObject, {}, "o9");
  ExpectRefused(std::move(orphan), Act() + ", new object 'o9': needs a parent workspace");
  ActionBatch missing;
  missing.PostDescriptor(EntityId{999}, "object.position", Vec3(0, 0, 0));
  ExpectRefused(std::move(missing),
                Act() + ", descriptor 'object.position': entity 999 does not exist");
}

TEST(BlackboardTest, ActionsMustBeRunningToCommit) {
  auto bb = Blackboard::OpenInMemory();
  Cell cell = MakeCell(*bb);
  EXPECT_EQ(bb->Commit(42, ActionBatch()).status().message(), "action 42 does not exist");
  EXPECT_EQ(bb->Commit(1, ActionBatch()).status().message(),
            "action 1 is not running (it succeeded)");
  EXPECT_EQ(bb->BeginAction({cell.session, "", "range", 0}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(bb->BeginAction({cell.session, "a.b", "range", 77}).status().message(),
            "target entity 77 does not exist");
}

TEST(BlackboardTest, AStoreThatRefusesAWriteLeavesMemoryUnchanged) {
  auto store = std::make_unique<MemoryStore>();
  MemoryStore* raw = store.get();
  auto bb = *Blackboard::Open(std::move(store));
  Cell cell = MakeCell(*bb);
  ActionId a = *bb->BeginAction({cell.session, "range.surface_normal", "range", cell.surface});
  Snapshot before = bb->snapshot();

  // When the disk is full,
  raw->FailNextWrites(1, Status(StatusCode::kResourceExhausted, "disk full"));
  ActionBatch b;
  b.PostDescriptor(cell.surface, "surface.plane", PlaneZ(0.07),
                   PostOptions::Superseding(cell.plane));
  ActionBatch copy = b;
  Result<CommitReceipt> r = bb->Commit(a, std::move(b));
  // then the commit fails with the store's error and nothing changes in memory,
  EXPECT_EQ(r.status().code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(bb->snapshot()->last_seq(), before->last_seq());
  EXPECT_EQ(bb->snapshot()->Current(cell.surface, "surface.plane")->id, cell.plane);
  // and the same batch goes through once the store works again.
  ASSERT_TRUE(bb->Commit(a, std::move(copy)).ok());
  EXPECT_NE(bb->snapshot()->Current(cell.surface, "surface.plane")->id, cell.plane);
}

TEST(BlackboardTest, DecisionsAreRecordedAndChecked) {
  auto bb = Blackboard::OpenInMemory();
  Cell cell = MakeCell(*bb);
  Decision d;
  d.session = cell.session;
  d.chooser = "rules";
  d.knowledge_source = "range.surface_normal";
  d.target = cell.surface;
  d.explanation_json = R"({"candidates": 3, "winner_cost": 6})";
  Result<DecisionId> id = bb->RecordDecision(d);
  ASSERT_TRUE(id.ok());
  const Decision* stored = bb->snapshot()->decision(*id);
  ASSERT_NE(stored, nullptr);
  EXPECT_EQ(stored->chooser, "rules");
  EXPECT_EQ(stored->seq, bb->snapshot()->last_seq());
  d.chooser = "dice";
  EXPECT_EQ(bb->RecordDecision(d).status().message(),
            "a decision's chooser is 'rules' or 'operator', not 'dice'");
  d.chooser = "operator";
  d.explanation_json = "{";
  EXPECT_FALSE(bb->RecordDecision(d).ok());
}

TEST(RegistryTest, BuiltinHasTheElevenDescriptorsOfTable33) {
  DescriptorRegistry r = DescriptorRegistry::Builtin();
  EXPECT_EQ(r.size(), 11u);
  EXPECT_EQ(r.Find("surface.plane")->reference, "d7");
  EXPECT_EQ(r.Find("vertex.location")->level, EntityKind::kVertex);
  EXPECT_EQ(r.Find("nothing"), nullptr);
  // More can be registered; a conflicting definition cannot.
  EXPECT_TRUE(r.Register({"object.category", EntityKind::kObject, ValueType::kText, "", ""}).ok());
  EXPECT_TRUE(r.Register({"object.category", EntityKind::kObject, ValueType::kText, "", ""}).ok());
  EXPECT_EQ(
      r.Register({"object.category", EntityKind::kSurface, ValueType::kText, "", ""}).message(),
      "descriptor 'object.category' is already registered as a text of an object, not a "
      "text of a surface");
}

}  // namespace
}  // namespace aex::blackboard
