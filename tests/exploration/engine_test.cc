// The engine driven step by step as an operator (or the service) drives it: offer, an
// operator's choice, run, pause; then the process ends with an action running, the database
// is opened again and the session resumes without repeating what was committed.
#include "exploration/engine.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "daemon/sim_cell.h"
#include "exploration/report.h"
#include "support/temp_dir.h"

namespace aex::exploration {
namespace {

using namespace aex::blackboard;

const std::string kSource = AEX_SOURCE_DIR;

std::unique_ptr<daemon::SimCell> Scene(const std::string& name) {
  auto cell =
      daemon::SimCell::Open(kSource + "/scenes/" + name, kSource + "/rules/sensor_profiles.json");
  EXPECT_TRUE(cell.ok()) << cell.status().ToString();
  return cell.ok() ? std::move(*cell) : nullptr;
}

EngineOptions Options(const std::string& db, scheduler::Mode mode) {
  EngineOptions o;
  o.rules_dir = kSource + "/rules";
  o.plugin_dir = AEX_PLUGIN_DIR;
  o.db_path = db;
  o.mode = mode;
  return o;
}

// The (knowledge source, target) of every action of the session that succeeded.
std::multiset<std::pair<std::string, EntityId>> Succeeded(const State& s) {
  std::multiset<std::pair<std::string, EntityId>> out;
  for (size_t id = 1; id <= s.action_count(); ++id) {
    const Action* a = s.action(static_cast<ActionId>(id));
    if (a->state == ActionState::kSucceeded && a->sensor != "none")
      out.insert({a->knowledge_source, a->target});
  }
  return out;
}

TEST(EngineTest, StepByStepThenTheProcessEndsAndTheSessionResumesWithoutRepeatingAnAction) {
  aex::testing::TempDir dir;
  const std::string db = dir.File("bb.sqlite");
  std::multiset<std::pair<std::string, EntityId>> before;
  std::pair<std::string, EntityId> interrupted;
  size_t objects = 0;
  {
    auto cell = Scene("experiment-1.json");
    Result<std::unique_ptr<Engine>> opened =
        Engine::Open(cell.get(), Options(db, scheduler::Mode::kOperator));
    ASSERT_TRUE(opened.ok()) << opened.status().ToString();
    Engine& engine = **opened;
    EXPECT_FALSE(engine.resumed());

    // Given the agenda with ratings and why...
    const scheduler::Agenda agenda = engine.Offer();
    ASSERT_FALSE(agenda.activations.empty());
    for (const scheduler::Activation& a : agenda.activations) {
      EXPECT_GT(a.rating, 0) << a.knowledge_source;
      EXPECT_FALSE(a.contributions.empty()) << a.knowledge_source;
    }
    // ...in operator mode nothing runs until the operator chooses.
    Result<StepResult> waiting = engine.Step();
    ASSERT_TRUE(waiting.ok());
    EXPECT_EQ(waiting->kind, StepResult::Kind::kWaiting);
    const EntityId workspace = engine.snapshot()->EntitiesOfKind(EntityKind::kWorkspace).at(0);
    ASSERT_TRUE(engine.Choose("vision.localize_objects", workspace, "alice", "look first").ok());
    Result<StepResult> look = engine.Step();
    ASSERT_TRUE(look.ok()) << look.status().ToString();
    ASSERT_EQ(look->kind, StepResult::Kind::kRan);
    EXPECT_EQ(look->chooser, "operator");
    EXPECT_FALSE(look->outcome.failed) << look->outcome.reason;
    EXPECT_EQ(engine.snapshot()->action(look->action)->state, ActionState::kSucceeded);

    // Then two steps the rules choose, then a pause.
    engine.controller().SetMode(scheduler::Mode::kAuto, "alice", "go on");
    for (int i = 0; i < 2; ++i) {
      ASSERT_TRUE(engine.Settle().ok());
      Result<StepResult> r = engine.Step();
      ASSERT_TRUE(r.ok());
      ASSERT_EQ(r->kind, StepResult::Kind::kRan);
      EXPECT_EQ(r->chooser, "rules");
    }
    ASSERT_TRUE(engine.Settle().ok());
    engine.controller().Pause("alice", "coffee");
    Result<StepResult> paused = engine.Step();
    ASSERT_TRUE(paused.ok());
    EXPECT_EQ(paused->kind, StepResult::Kind::kWaiting);
    EXPECT_EQ(paused->why, "paused");

    // The process ends while the next activation runs: its action is begun, never committed.
    const scheduler::Agenda next = engine.Offer();
    ASSERT_FALSE(next.activations.empty());
    const scheduler::Activation& a = next.activations.front();
    interrupted = {a.knowledge_source, a.target};
    ASSERT_TRUE(engine.blackboard()
                    .BeginAction({engine.session(), a.knowledge_source, a.sensor, a.target})
                    .ok());
    before = Succeeded(*engine.snapshot());
    objects = engine.snapshot()->EntitiesOfKind(EntityKind::kObject).size();
    EXPECT_EQ(objects, 1u);
  }

  // When the database is opened again, the session resumes: the same session and workspace.
  auto cell = Scene("experiment-1.json");
  Result<std::unique_ptr<Engine>> opened =
      Engine::Open(cell.get(), Options(db, scheduler::Mode::kAuto));
  ASSERT_TRUE(opened.ok()) << opened.status().ToString();
  Engine& engine = **opened;
  EXPECT_TRUE(engine.resumed());
  EXPECT_EQ(engine.session(), 1);
  EXPECT_EQ(engine.snapshot()->session_count(), 1u);
  EXPECT_EQ(engine.snapshot()->EntitiesOfKind(EntityKind::kWorkspace).size(), 1u);
  EXPECT_EQ(engine.blackboard().interrupted_at_open().size(), 1u);
  std::string stop;
  for (int i = 0; i < 200 && stop.empty(); ++i) {
    ASSERT_TRUE(engine.Settle().ok());
    Result<StepResult> r = engine.Step();
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    if (r->kind == StepResult::Kind::kStopped) stop = r->stop_reason;
  }
  EXPECT_EQ(stop, "nothing applicable is left");
  ASSERT_TRUE(engine.Stop(stop).ok());
  // Nothing committed before was run again; the interrupted one was redone.
  const auto after = Succeeded(*engine.snapshot());
  for (const auto& done : before)
    EXPECT_EQ(after.count(done), before.count(done)) << done.first << " on " << done.second;
  EXPECT_EQ(after.count(interrupted), before.count(interrupted) + 1) << interrupted.first;
  EXPECT_EQ(engine.snapshot()->EntitiesOfKind(EntityKind::kObject).size(), objects);

  // The report comes from the database: one object, the block, modelled.
  Result<std::string> report = BuildReport(*engine.snapshot(), 0, cell->truth());
  ASSERT_TRUE(report.ok());
  const nlohmann::json r = nlohmann::json::parse(*report);
  EXPECT_EQ(r["stop_reason"], "nothing applicable is left");
  ASSERT_EQ(r["objects"].size(), 1u);
  EXPECT_EQ(r["objects"][0]["truth"]["id"], "block");
  EXPECT_FALSE(r["objects"][0]["model"].is_null());
}

TEST(EngineTest, ADatabaseOfAnotherSceneIsRefusedAndKeptAsItWas) {
  aex::testing::TempDir dir;
  const std::string db = dir.File("bb.sqlite");
  {
    auto cell = Scene("experiment-1.json");
    ASSERT_TRUE(Engine::Open(cell.get(), Options(db, scheduler::Mode::kAuto)).ok());
  }
  auto other = Scene("experiment-2.json");
  Result<std::unique_ptr<Engine>> opened =
      Engine::Open(other.get(), Options(db, scheduler::Mode::kAuto));
  ASSERT_FALSE(opened.ok());
  EXPECT_EQ(opened.status().message(),
            db + ": the database holds the exploration of 'experiment-1', not of "
                 "'experiment-2'; give another database or remove this one");
  auto cell = Scene("experiment-1.json");
  Result<std::unique_ptr<Engine>> again =
      Engine::Open(cell.get(), Options(db, scheduler::Mode::kAuto));
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE((*again)->resumed());
}

// Given a stopped arm, the step's action fails and is committed with its kind (aborted), and a
// sensor disabled at the start is reported with why.
TEST(EngineTest, AFailedActionIsCommittedWithItsKind) {
  aex::testing::TempDir dir;
  auto cell = Scene("experiment-1.json");
  EngineOptions o = Options("", scheduler::Mode::kAuto);
  o.disabled = {{"vision", "not today"}};
  Result<std::unique_ptr<Engine>> opened = Engine::Open(cell.get(), o);
  ASSERT_TRUE(opened.ok());
  Engine& engine = **opened;
  cell->workcell().arm->Stop();  // every motion is refused: aborted
  Result<StepResult> r = engine.Step();
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->kind, StepResult::Kind::kRan);
  EXPECT_TRUE(r->outcome.failed);
  EXPECT_EQ(r->outcome.failure, FailureKind::kAborted);
  EXPECT_EQ(engine.snapshot()->action(r->action)->failure, FailureKind::kAborted);
  EXPECT_EQ(engine.controller().degraded().at("vision"), "not today");
}

}  // namespace
}  // namespace aex::exploration
