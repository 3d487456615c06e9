#include "scheduler/agenda.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "blackboard/blackboard.h"
#include "scheduler/controller.h"
#include "support/rules.h"

namespace aex::scheduler {
namespace {

using namespace aex::blackboard;
using testing::Edit;
using testing::ReadRules;

Rulebook Rules() { return *Rulebook::LoadDirectory(std::string(AEX_SOURCE_DIR) + "/rules"); }
SchedulingPolicy Policy(const Rulebook& rules) {
  return *ParseSchedulingPolicy(ReadRules("scheduling.json"), rules);
}

// A blackboard with a workspace (counted) and one object whose position only is known.
struct Board {
  Board() {
    BlackboardOptions options;
    EXPECT_TRUE(rules.RegisterDescriptors(&options.registry).ok());
    bb = Blackboard::OpenInMemory(std::move(options));
    session = *bb->StartSession("agenda");
    ActionId a = *bb->BeginAction({session, "vision.localize_objects", "vision", 0});
    ActionBatch batch;
    EntityRef w = batch.NewEntity(EntityKind::kWorkspace, {}, "cell");
    batch.PostDescriptor(w, "workspace.object_count", int64_t{1});
    EntityRef o = batch.NewEntity(EntityKind::kObject, w, "o1");
    batch.PostDescriptor(o, "object.position", geometry::Vec3(0.1, 0.1, 0));
    auto r = bb->Commit(a, std::move(batch));
    workspace = r->entities[0];
    object = r->entities[1];
  }
  void Post(EntityId e, const std::string& name, Value v, const std::string& sensor = "none") {
    ActionId a = *bb->BeginAction({session, "test", sensor, e});
    ActionBatch batch;
    batch.PostDescriptor(e, name, std::move(v));
    ASSERT_TRUE(bb->Commit(a, std::move(batch)).ok());
  }
  Rulebook rules = Rules();
  std::unique_ptr<Blackboard> bb;
  SessionId session = 0;
  EntityId workspace = 0, object = 0;
};

const std::set<std::string> kAll = {"vision", "range", "force", "tactile"};

TEST(AgendaTest, RatingsFollowTables34And35WorkedByHand) {
  Board b;
  const SchedulingPolicy policy = Policy(b.rules);
  // Surface type (d5) needs position (known) and bbox (d4, missing).
  //  range:   C(d5, range) 5 + bbox by its cheapest sensor (range, 2) = 7; / 0.9; + 0.01 x 15 s
  //  tactile: C(d5, tactile) 4 + bbox by range 2 = 6; / 0.85; + 0.01 x 20 s
  const std::vector<Candidate> candidates = {
      {"range.surface_type", "range", b.object, {"object.surface_type"}},
      {"tactile.press_type", "tactile", b.object, {"object.surface_type"}}};
  Agenda agenda = RateCandidates(b.rules, policy, {}, kAll, *b.bb->snapshot(), candidates);
  ASSERT_EQ(agenda.activations.size(), 2u);
  EXPECT_EQ(agenda.activations[0].knowledge_source, "tactile.press_type");
  EXPECT_NEAR(agenda.activations[0].rating, 6 / 0.85 + 0.2, 1e-9);
  EXPECT_NEAR(agenda.activations[1].rating, 7 / 0.9 + 0.15, 1e-9);
  EXPECT_EQ(agenda.activations[0].contributions[0].source, "cost");
  EXPECT_EQ(agenda.activations[0].contributions[0].value, 6);
  // Without the laser, tactile's bbox must come from vision (6): (4 + 6) / 0.85 + 0.2; the range
  // activation leaves the agenda with the reason.
  agenda = RateCandidates(b.rules, policy, {}, {"vision", "force", "tactile"}, *b.bb->snapshot(),
                          candidates);
  ASSERT_EQ(agenda.activations.size(), 1u);
  EXPECT_NEAR(agenda.activations[0].rating, 10 / 0.85 + 0.2, 1e-9);
  ASSERT_EQ(agenda.excluded.size(), 1u);
  EXPECT_EQ(agenda.excluded[0].reason, "sensor range is not usable");
  // Once the bbox is known, only C(d5, s) is left.
  b.Post(b.object, "object.bbox",
         geometry::Box3(geometry::Vec3(0, 0, 0), geometry::Vec3(0.1, 0.1, 0.05)));
  agenda = RateCandidates(b.rules, policy, {}, kAll, *b.bb->snapshot(), candidates);
  EXPECT_NEAR(agenda.activations[0].rating, 4 / 0.85 + 0.2, 1e-9);
  // And when the surface type is known (not a hypothesis another sensor could check), nothing
  // is left to do.
  b.Post(b.object, "object.surface_type", std::string("planar"), "range");
  agenda = RateCandidates(b.rules, policy, {}, kAll, *b.bb->snapshot(), {candidates[0]});
  EXPECT_TRUE(agenda.activations.empty());
  EXPECT_EQ(agenda.excluded[0].reason, "nothing it produces is missing on the target");
}

TEST(AgendaTest, ALessAccurateSensorIsRatedByItsErrorAgainstTheBest) {
  Board b;
  const SchedulingPolicy policy = Policy(b.rules);
  ASSERT_EQ(policy.accuracy_exponent, 0.5);
  // The object's bbox (d4), Table 3.5 with the measures of rules/costs.json:
  //  range:  2 / 0.9 + 0.01 x 40 s; its 2 mm is the best error, no accuracy factor
  //  vision: 6 / 0.8 x (5 mm / 2 mm)^0.5 + 0.01 x 3 s
  const std::vector<Candidate> candidates = {
      {"range.surface_count", "range", b.object, {"object.bbox"}},
      {"vision.bbox", "vision", b.object, {"object.bbox"}}};
  const Agenda agenda = RateCandidates(b.rules, policy, {}, kAll, *b.bb->snapshot(), candidates);
  ASSERT_EQ(agenda.activations.size(), 2u);
  EXPECT_EQ(agenda.activations[0].sensor, "range");
  EXPECT_NEAR(agenda.activations[0].rating, 2 / 0.9 + 0.4, 1e-9);
  EXPECT_NEAR(agenda.activations[1].rating, 6 / 0.8 * std::sqrt(0.005 / 0.002) + 0.03, 1e-9);
  const auto has_accuracy = [](const Activation& a) {
    return std::any_of(a.contributions.begin(), a.contributions.end(),
                       [](const Contribution& c) { return c.source == "accuracy"; });
  };
  EXPECT_FALSE(has_accuracy(agenda.activations[0]));
  EXPECT_TRUE(has_accuracy(agenda.activations[1]));
}

TEST(AgendaTest, AnErrorTheCellMeasuredReplacesTheRulesFigureAndSaysWhy) {
  Board b;
  const SchedulingPolicy policy = Policy(b.rules);
  // The wrist's top plane (d7): Table 3.5's 0.12 rad against the laser's 0.009 ...
  Candidate touch{"force.surface_normal", "force", b.object, {"surface.plane"}};
  touch.expected["surface.plane"] = {std::nullopt, "uncalibrated: no force calibration"};
  const auto accuracy = [&](const Candidate& c) {
    const Agenda a = RateCandidates(b.rules, policy, {}, kAll, *b.bb->snapshot(), {c});
    EXPECT_EQ(a.activations.size(), 1u);
    for (const Contribution& x : a.activations.at(0).contributions)
      if (x.source == "accuracy") return x;
    return Contribution{};
  };
  Contribution x = accuracy(touch);
  EXPECT_NEAR(x.value, std::sqrt(0.12 / 0.009), 1e-9);
  EXPECT_NE(x.detail.find("rules/costs.json's: uncalibrated: no force calibration"),
            std::string::npos)
      << x.detail;
  // ... and calibrated, what the calibration measured: 0.004 rad, better than the laser's.
  touch.expected["surface.plane"] = {0.004, "calibrated 2026-12-18T06:00:00Z"};
  x = accuracy(touch);
  EXPECT_NEAR(x.value, 1.0, 1e-9);
  EXPECT_NE(x.detail.find("expected error 0.004 (measured: calibrated 2026-12-18"),
            std::string::npos)
      << x.detail;
  // Measured, but worse than the rules' best: rated by the measurement.
  touch.expected["surface.plane"] = {0.036, "calibrated, 2 deg rms"};
  EXPECT_NEAR(accuracy(touch).value, 2.0, 1e-9);
}

TEST(AgendaTest, AnOperatorsWeightLiftsARulesExclusion) {
  Board b;
  const SchedulingPolicy policy = Policy(b.rules);
  const std::vector<Candidate> calibration = {
      {"force.calibration", "force", b.workspace, {"workspace.force_calibration"}}};
  Control control;
  Agenda agenda = RateCandidates(b.rules, policy, control, kAll, *b.bb->snapshot(), calibration);
  ASSERT_EQ(agenda.excluded.size(), 1u);
  EXPECT_NE(agenda.excluded[0].reason.find("rule calibrate-on-request excludes it"),
            std::string::npos);
  control.rule_weight["calibrate-on-request"] = 1.0;
  agenda = RateCandidates(b.rules, policy, control, kAll, *b.bb->snapshot(), calibration);
  ASSERT_EQ(agenda.activations.size(), 1u);
  EXPECT_EQ(agenda.activations[0].contributions.back().source, "rule:calibrate-on-request");
  EXPECT_EQ(agenda.activations[0].contributions.back().value, 1.0);
}

TEST(AgendaTest, RulesMultiplyOrExcludeAndTheOperatorCanReweight) {
  Board b;
  const SchedulingPolicy policy = Policy(b.rules);
  b.Post(b.object, "object.category", std::string("compliant"));
  const std::vector<Candidate> candidates = {
      {"tactile.trace_edges", "tactile", b.object, {"edge.pose"}},
      {"range.centroid_height", "range", b.object, {"object.position"}},
      {"range.scan_workspace", "range", b.workspace, {"workspace.relative_positions"}}};
  Control control;
  Agenda agenda = RateCandidates(b.rules, policy, control, kAll, *b.bb->snapshot(), candidates);
  ASSERT_EQ(agenda.excluded.size(), 1u);
  EXPECT_EQ(agenda.excluded[0].candidate.knowledge_source, "tactile.trace_edges");
  EXPECT_EQ(agenda.excluded[0].reason,
            "rule no-tracing-on-foam excludes it: a compliant object gets no contour tracing");
  ASSERT_EQ(agenda.activations.size(), 2u);
  const Activation* height = agenda.activations[0].knowledge_source == "range.centroid_height"
                                 ? &agenda.activations[0]
                                 : &agenda.activations[1];
  EXPECT_EQ(height->contributions.back().source, "rule:height-before-scans");
  EXPECT_EQ(height->contributions.back().value, 0.8);
  const double before = height->rating;
  control.rule_weight["height-before-scans"] = 0.4;
  control.sensor_preference["range"] = 0.5;
  agenda = RateCandidates(b.rules, policy, control, kAll, *b.bb->snapshot(), candidates);
  for (const Activation& a : agenda.activations) {
    if (a.knowledge_source == "range.centroid_height") {
      EXPECT_NEAR(a.rating, before * 0.5 * 0.5, 1e-9);
    }
  }
  control.disabled_sources.insert("range.scan_workspace");
  control.banned_sensors.insert("range");
  agenda = RateCandidates(b.rules, policy, control, kAll, *b.bb->snapshot(), candidates);
  EXPECT_TRUE(agenda.activations.empty());
  EXPECT_EQ(agenda.excluded.size(), 3u);
}

TEST(SchedulingPolicyTest, EachKindOfMistakeIsNamedWithItsFileAndRule) {
  const Rulebook rules = Rules();
  const RulesText good = ReadRules("scheduling.json");
  ASSERT_TRUE(ParseSchedulingPolicy(good, rules).ok());
  struct Case {
    std::string from, to, expect;
  };
  const std::vector<Case> cases = {
      {"\"sensor\": \"", "\"sensor\": \"vison", ""},
      {"\"target_kind\": \"workspace\"", "\"target_kind\": \"worksapce\"",
       "rules/scheduling.json: rules[0] (top-down): when: unknown target_kind 'worksapce'; did you "
       "mean 'workspace'?"},
      {"\"object.category\": \"thin\"", "\"object.categry\": \"thin\"",
       "rules/scheduling.json: rules[3] (thin-prefers-imprint): when: unknown descriptor "
       "'object.categry'; did you mean "
       "'object.category'?"},
      {"\"multiply\": 0.5 }", "\"multiply\": -1 }",
       "rules/scheduling.json: rules[0] (top-down): 'multiply' must be > 0, got -1"},
      {"\"name\": \"verify-first\"", "\"name\": \"top-down\"",
       "rules/scheduling.json: rules[1] (top-down): a second rule named 'top-down'"},
      {"\"exclude\": true", "\"exclude\": true, \"multiply\": 2",
       "rules/scheduling.json: rules[4] (no-tracing-on-foam): expected exactly one of 'multiply' "
       "(a factor) or 'exclude' (true)"},
      {"\"max_actions\": 400", "\"max_actions\": 0.5",
       "rules/scheduling.json: stop: 'max_actions' must be a whole number >= 1, got 0.5"},
      {"\"rules\": [", "\"rulez\": [", "rules/scheduling.json: missing key 'rules'"},
      {"\"accuracy_exponent\": 0.5", "\"accuracy_exponent\": -2",
       "rules/scheduling.json: weights: 'accuracy_exponent' must be >= 0, got -2"},
      {"\"min_progress\": 0.01", "\"min_progress\": 1.5",
       "rules/scheduling.json: stop: 'min_progress' must be a fraction in [0, 1), got 1.5"},
      {"\"format\": \"aex-scheduling/1\",", "\"format\": \"aex-scheduling/1\"",
       "rules/scheduling.json:3:"},
  };
  for (const Case& c : cases) {
    if (c.expect.empty()) continue;
    Result<SchedulingPolicy> p = ParseSchedulingPolicy(Edit(good, c.from, c.to), rules);
    ASSERT_FALSE(p.ok()) << c.to;
    EXPECT_EQ(p.status().message().rfind(c.expect, 0), 0u) << p.status().message();
  }
  Result<SchedulingPolicy> sensor = ParseSchedulingPolicy(
      Edit(good, "{ \"hypothesis_pending\": true }", "{ \"sensor\": \"rnage\" }"), rules);
  ASSERT_FALSE(sensor.ok());
  EXPECT_NE(sensor.status().message().find("unknown sensor 'rnage'; did you mean 'range'?"),
            std::string::npos)
      << sensor.status().message();
}

// --- The controller ---------------------------------------------------------------------------

// Two knowledge sources that would give the surface type (d5), the pad's by a name no
// scheduling rule holds back: Table 3.5 alone rates them.
std::vector<Candidate> TwoCandidates(const Board& b) {
  return {{"range.surface_type", "range", b.object, {"object.surface_type"}},
          {"tactile.press_type", "tactile", b.object, {"object.surface_type"}}};
}

TEST(AgendaTest, ATargetOutOfTheArmsReachIsLeftOutWithWhy) {
  Board b;
  std::vector<Candidate> candidates = TwoCandidates(b);
  candidates[0].unreachable = "1.4 m from the shoulder, beyond the 1.0 m reach";
  const Agenda agenda =
      RateCandidates(b.rules, Policy(b.rules), {}, kAll, *b.bb->snapshot(), candidates);
  ASSERT_EQ(agenda.activations.size(), 1u);
  EXPECT_EQ(agenda.activations[0].knowledge_source, candidates[1].knowledge_source);
  ASSERT_EQ(agenda.excluded.size(), 1u);
  EXPECT_EQ(agenda.excluded[0].reason,
            "out of the arm's reach: 1.4 m from the shoulder, beyond the 1.0 m reach");
}

TEST(ControllerTest, AutoRunsTheBestAndExplainsWhy) {
  Board b;
  Controller c(&b.rules, Policy(b.rules));
  const Choice choice = c.Decide(*b.bb->snapshot(), TwoCandidates(b));
  ASSERT_TRUE(choice.run.has_value());
  EXPECT_EQ(choice.run->knowledge_source, "tactile.press_type");
  EXPECT_EQ(choice.chooser, "rules");
  const auto e = nlohmann::json::parse(choice.explanation_json);
  EXPECT_EQ(e["candidates"].size(), 2u);
  EXPECT_EQ(e["winner"]["knowledge_source"], "tactile.press_type");
  EXPECT_EQ(e["candidates"][1]["contributions"][0]["source"], "cost");
  // Stored with the decision and retrievable.
  Decision d;
  d.session = b.session;
  d.chooser = choice.chooser;
  d.knowledge_source = choice.run->knowledge_source;
  d.explanation_json = choice.explanation_json;
  const DecisionId id = *b.bb->RecordDecision(d);
  EXPECT_EQ(b.bb->snapshot()->decision(id)->explanation_json, choice.explanation_json);
}

TEST(ControllerTest, OperatorModeWaitsForAChoiceAndRefusesOneThatNoLongerHolds) {
  Board b;
  Controller c(&b.rules, Policy(b.rules), Mode::kOperator);
  Choice w = c.Decide(*b.bb->snapshot(), TwoCandidates(b));
  EXPECT_TRUE(w.waiting);
  EXPECT_FALSE(w.run.has_value());
  ASSERT_TRUE(c.Choose("range.surface_type", b.object, "ana", "the pad is being cleaned").ok());
  Choice r = c.Decide(*b.bb->snapshot(), TwoCandidates(b));
  ASSERT_TRUE(r.run.has_value());
  EXPECT_EQ(r.run->knowledge_source, "range.surface_type");
  EXPECT_EQ(r.chooser, "operator");
  ASSERT_TRUE(c.Choose("range.surface_type", 999, "ana", "a typo").ok());
  Choice gone = c.Decide(*b.bb->snapshot(), TwoCandidates(b));
  EXPECT_TRUE(gone.waiting);
  EXPECT_NE(gone.explanation_json.find("no longer holds"), std::string::npos);
  ASSERT_EQ(c.overrides().size(), 2u);
  EXPECT_EQ(c.overrides()[0].who, "ana");
  EXPECT_EQ(c.overrides()[0].why, "the pad is being cleaned");
  EXPECT_GT(c.overrides()[0].at, 1.7e9);
  EXPECT_FALSE(c.BanSensor("sonar", true, "ana", "").ok());
  EXPECT_FALSE(c.SetRuleWeight("no-such-rule", 2, "ana", "").ok());
  EXPECT_FALSE(c.PreferSensor("range", 0, "ana", "").ok());
}

// The life cycle: a candidate offered on the blackboard is rated; just before it runs it is
// checked once more, and it no longer holds when its target is gone, its inputs changed (the
// knowledge source stopped offering it), its sensor became unusable, or an override is against it.
TEST(ControllerTest, TheCheckJustBeforeTheRunSeesWhatChangedSinceTheDecision) {
  Board b;
  Controller c(&b.rules, Policy(b.rules));
  const Choice choice = c.Decide(*b.bb->snapshot(), TwoCandidates(b));
  ASSERT_TRUE(choice.run.has_value());
  const Activation a = *choice.run;
  std::string why;
  EXPECT_TRUE(c.StillHolds(a, *b.bb->snapshot(), TwoCandidates(b), &why));
  // Not offered any more (the knowledge source's inputs were superseded).
  EXPECT_FALSE(c.StillHolds(a, *b.bb->snapshot(), {}, &why));
  EXPECT_EQ(why, "the knowledge source no longer offers it (its inputs changed)");
  // Its target gone.
  Activation ghost = a;
  ghost.target = 999;
  EXPECT_FALSE(c.StillHolds(ghost, *b.bb->snapshot(), {}, &why));
  EXPECT_EQ(why, "its target is gone");
  // An override made in between.
  ASSERT_TRUE(c.DisableSource(a.knowledge_source, true, "ana", "not now").ok());
  EXPECT_FALSE(c.StillHolds(a, *b.bb->snapshot(), TwoCandidates(b), &why));
  EXPECT_EQ(why, "the operator disabled " + a.knowledge_source);
  ASSERT_TRUE(c.DisableSource(a.knowledge_source, false, "ana", "go on").ok());
  // Its sensor reported unusable.
  c.SetSensorUsable(a.sensor, false, "the device reports failed");
  EXPECT_FALSE(c.StillHolds(a, *b.bb->snapshot(), TwoCandidates(b), &why));
  EXPECT_EQ(why, "sensor " + a.sensor + " is not usable");
  EXPECT_EQ(c.degraded().at(a.sensor), "the device reports failed");
  // A degradation does not replace an unusable sensor's reason, and leaves a usable one on.
  c.NoteSensorDegraded(a.sensor, "the device reports degraded: 2 timeouts");
  EXPECT_EQ(c.degraded().at(a.sensor), "the device reports failed");
  c.NoteSensorDegraded("vision", "the device reports degraded: readings drop out");
  EXPECT_TRUE(c.sensors().at("vision").usable);
  EXPECT_EQ(c.degraded().at("vision"), "the device reports degraded: readings drop out");
}

TEST(ControllerTest, AnActivationOutOfReachIsDroppedAtOnceAnotherAfterTwoFailures) {
  Board b;
  Controller c(&b.rules, Policy(b.rules));
  const std::vector<Candidate> both = TwoCandidates(b);
  Activation range{}, tactile{};
  for (const Activation& a : c.Rate(*b.bb->snapshot(), both).activations)
    (a.sensor == "range" ? range : tactile) = a;
  ASSERT_EQ(range.sensor, "range");
  ASSERT_EQ(tactile.sensor, "tactile");
  c.Record(range,
           {true, FailureKind::kUnreachable, "unreachable: the tool would tilt 70 deg", 0, 0.5},
           *b.bb->snapshot());
  c.Record(tactile, {true, FailureKind::kNoReading, "no contact: nothing under the pad", 0, 0.5},
           *b.bb->snapshot());
  Agenda agenda = c.Rate(*b.bb->snapshot(), both);
  ASSERT_EQ(agenda.activations.size(), 1u);
  EXPECT_EQ(agenda.activations[0].sensor, "tactile");
  c.Record(tactile, {true, FailureKind::kNoReading, "no contact: nothing under the pad", 0, 0.5},
           *b.bb->snapshot());
  agenda = c.Rate(*b.bb->snapshot(), both);
  EXPECT_TRUE(agenda.activations.empty());
  ASSERT_EQ(agenda.excluded.size(), 2u);
  std::set<std::string> reasons;
  for (const Excluded& e : agenda.excluded) reasons.insert(e.reason);
  EXPECT_TRUE(reasons.count("out of the arm's reach: unreachable: the tool would tilt 70 deg"));
  EXPECT_TRUE(
      reasons.count("failed 2 times on this target; last: no contact: nothing under the pad"));
}

TEST(ControllerTest, StepModePausesAfterEachRunAndAbortStops) {
  Board b;
  Controller c(&b.rules, Policy(b.rules), Mode::kStep);
  EXPECT_TRUE(c.Decide(*b.bb->snapshot(), TwoCandidates(b)).run.has_value());
  EXPECT_TRUE(c.paused());
  EXPECT_TRUE(c.Decide(*b.bb->snapshot(), TwoCandidates(b)).waiting);
  c.Resume("ana", "next");
  EXPECT_TRUE(c.Decide(*b.bb->snapshot(), TwoCandidates(b)).run.has_value());
  c.Abort("ana", "the part must go");
  EXPECT_EQ(c.Decide(*b.bb->snapshot(), TwoCandidates(b)).stop_reason,
            "aborted by the operator: ana: the part must go");
}

TEST(ControllerTest, ASensorThatKeepsFailingLeavesTheAgendaAndTheAlternateRises) {
  Board b;
  SchedulingPolicy policy = Policy(b.rules);
  policy.failures_to_drop =
      5;  // keep offering the same activation: only the sensor's health counts here
  Controller c(&b.rules, policy);
  for (int i = 0; i < 3; ++i) {
    const Choice choice = c.Decide(*b.bb->snapshot(), TwoCandidates(b));
    ASSERT_EQ(choice.run->sensor, "tactile");
    // A target-specific failure does not count against the sensor; the sensor's own does.
    c.Record(*choice.run,
             {true, FailureKind::kSensorFault, "sensor failed: timed out: no imprint", 0, 1.0},
             *b.bb->snapshot());
  }
  EXPECT_FALSE(c.sensors().at("tactile").usable);
  EXPECT_NE(c.degraded().at("tactile").find("failed 3 times in a row"), std::string::npos);
  const Choice after = c.Decide(*b.bb->snapshot(), TwoCandidates(b));
  ASSERT_TRUE(after.run.has_value());
  EXPECT_EQ(after.run->sensor, "range");
}

TEST(ControllerTest, EveryStopReason) {
  Board b;
  SchedulingPolicy policy = Policy(b.rules);
  {
    Controller c(&b.rules, policy);
    EXPECT_EQ(c.Decide(*b.bb->snapshot(), {}).stop_reason, "nothing applicable is left");
  }
  {
    policy.max_actions = 1;
    Controller c(&b.rules, policy);
    const Choice first = c.Decide(*b.bb->snapshot(), TwoCandidates(b));
    c.Record(*first.run, {false, FailureKind::kNone, "", 1, 1.0}, *b.bb->snapshot());
    EXPECT_EQ(c.Decide(*b.bb->snapshot(), TwoCandidates(b)).stop_reason,
              "action limit reached: 1 actions (rules/scheduling.json)");
    policy.max_actions = 400;
  }
  {
    Goal goal;
    goal.kind = Goal::Kind::kDescriptors;
    goal.descriptors = {"object.position"};
    Controller c(&b.rules, policy, Mode::kAuto, goal);
    EXPECT_EQ(c.Decide(*b.bb->snapshot(), TwoCandidates(b)).stop_reason,
              "goal reached: every object has the requested descriptors");
  }
  {
    policy.progress_window = 2;
    Controller c(&b.rules, policy);
    std::set<std::string> ran;
    for (int i = 0; i < 2; ++i) {
      const Choice choice = c.Decide(*b.bb->snapshot(), TwoCandidates(b));
      ASSERT_TRUE(choice.run.has_value());
      ran.insert(choice.run->knowledge_source);
      c.Record(*choice.run, {false, FailureKind::kNone, "", 0, 1.0},
               *b.bb->snapshot());  // succeeded, changed nothing
    }
    // Measured once what they found is settled (at the next decision): the object is finished,
    // and left to what was not tried on it yet; once that changes nothing too, nothing is
    // offered.
    Choice next = c.Decide(*b.bb->snapshot(), TwoCandidates(b));
    EXPECT_EQ(c.finished_objects().at(b.object), "no progress over its last 2 actions");
    if (ran.size() < 2) {
      ASSERT_TRUE(next.run.has_value());
      EXPECT_EQ(ran.count(next.run->knowledge_source), 0u);
      c.Record(*next.run, {false, FailureKind::kNone, "", 0, 1.0}, *b.bb->snapshot());
      next = c.Decide(*b.bb->snapshot(), TwoCandidates(b));
    }
    EXPECT_EQ(next.stop_reason, "nothing applicable is left");
  }
}

TEST(ControllerTest, ProgressIsWhatTheObjectGainedNotWhatWasPosted) {
  Board b;
  SchedulingPolicy policy = Policy(b.rules);
  policy.progress_window = 2;
  Controller c(&b.rules, policy);
  const auto act = [&](const char* name, Value v) {
    const Choice choice = c.Decide(*b.bb->snapshot(), TwoCandidates(b));
    ASSERT_TRUE(choice.run.has_value());
    b.Post(b.object, name, std::move(v), choice.run->sensor);
    c.Record(*choice.run, {false, FailureKind::kNone, "", 1, 1.0}, *b.bb->snapshot());
  };
  // A descriptor the object did not hold is progress; the same one estimated again is not,
  // though each action posted something.
  act("object.bbox", geometry::Box3(geometry::Vec3(0, 0, 0), geometry::Vec3(0.2, 0.2, 0.05)));
  EXPECT_TRUE(c.finished_objects().empty());
  act("object.position", geometry::Vec3(0.1, 0.1, 0.002));
  EXPECT_TRUE(c.finished_objects().empty());
  act("object.position", geometry::Vec3(0.1, 0.1, 0.003));
  c.Decide(*b.bb->snapshot(), TwoCandidates(b));  // settles the last one
  EXPECT_EQ(c.finished_objects().at(b.object), "no progress over its last 2 actions");
}

// A view that confirms what was known is no progress; one that suspects a face no sensor has
// measured yet (a new hypothesis, for a look of its own) is, though it posts the same
// descriptor.
TEST(ControllerTest, AViewSuspectingAFaceIsProgress) {
  Board b;
  SchedulingPolicy policy = Policy(b.rules);
  policy.progress_window = 2;
  Controller c(&b.rules, policy);
  const auto view = [&](const char* views) {
    const Choice choice = c.Decide(*b.bb->snapshot(), TwoCandidates(b));
    ASSERT_TRUE(choice.run.has_value());
    b.Post(b.object, "object.views", JsonText{views}, choice.run->sensor);
    c.Record(*choice.run, {false, FailureKind::kNone, "", 1, 1.0}, *b.bb->snapshot());
  };
  const char* one = R"([{"outcome": "confirmed"}])";
  const char* suspecting =
      R"([{"outcome": "confirmed"}, {"outcome": "confirmed", "suspected_faces": [{"area_m2": 1e-4}]}])";
  const char* three =
      R"([{"outcome": "confirmed"}, {"outcome": "confirmed", "suspected_faces": [{"area_m2": 1e-4}]},
          {"outcome": "confirmed"}])";
  view(one);         // a new descriptor: progress
  view(suspecting);  // a suspected face: progress
  c.Decide(*b.bb->snapshot(), TwoCandidates(b));
  EXPECT_TRUE(c.finished_objects().empty());
  view(three);  // nothing new
  view(three);
  c.Decide(*b.bb->snapshot(), TwoCandidates(b));
  EXPECT_EQ(c.finished_objects().at(b.object), "no progress over its last 2 actions");
}

// A look that settles a face of the model's list to verify (the list shrinks) is progress,
// though it measured nothing new; one after which the list is as long, or longer, is not.
TEST(ControllerTest, AFaceToVerifySettledIsProgress) {
  Board b;
  SchedulingPolicy policy = Policy(b.rules);
  policy.progress_window = 2;
  Controller c(&b.rules, policy);
  const auto look = [&](int faces) {
    const Choice choice = c.Decide(*b.bb->snapshot(), TwoCandidates(b));
    ASSERT_TRUE(choice.run.has_value());
    nlohmann::json list = {{"vertices", nlohmann::json::array()},
                           {"surfaces", nlohmann::json::array()},
                           {"faces", nlohmann::json::array()}};
    for (int k = 0; k < faces; ++k) list["faces"].push_back({{"area_m2", 1e-4 * (k + 1)}});
    b.Post(b.object, "object.verification", JsonText{list.dump()}, choice.run->sensor);
    c.Record(*choice.run, {false, FailureKind::kNone, "", 1, 1.0}, *b.bb->snapshot());
  };
  look(4);  // a new descriptor: progress
  look(3);  // a face settled
  look(2);
  c.Decide(*b.bb->snapshot(), TwoCandidates(b));
  EXPECT_TRUE(c.finished_objects().empty());
  look(2);  // nothing settled
  look(3);  // one more to verify, none settled
  c.Decide(*b.bb->snapshot(), TwoCandidates(b));
  EXPECT_EQ(c.finished_objects().at(b.object), "no progress over its last 2 actions");
}

// A look aimed at a place no view was aimed at before (another part of a face, 10 mm and more
// away, or one facing 10 deg and more otherwise) is progress, though it confirmed only what was
// known; looks again at places looked at before, or within 10 mm and 10 deg of them, are not.
TEST(ControllerTest, ALookAimedAtANewPlaceIsProgress) {
  Board b;
  SchedulingPolicy policy = Policy(b.rules);
  policy.progress_window = 2;
  Controller c(&b.rules, policy);
  nlohmann::json views = nlohmann::json::array();
  const auto look = [&](double x, double nz) {
    const Choice choice = c.Decide(*b.bb->snapshot(), TwoCandidates(b));
    ASSERT_TRUE(choice.run.has_value());
    views.push_back(
        {{"outcome", "confirmed"},
         {"face", {{"point", {x, 0.1, 0.02}}, {"normal", {0, -std::sqrt(1 - nz * nz), nz}}}}});
    b.Post(b.object, "object.views", JsonText{views.dump()}, choice.run->sensor);
    c.Record(*choice.run, {false, FailureKind::kNone, "", 1, 1.0}, *b.bb->snapshot());
  };
  look(0.10, 0);     // a new descriptor: progress
  look(0.10, 0);     // the same place: the descriptor changed, but only as it had
  look(0.115, 0);    // 15 mm along the face: a new place
  look(0.115, 0.5);  // the same point, facing 30 deg otherwise: a new place
  c.Decide(*b.bb->snapshot(), TwoCandidates(b));
  EXPECT_TRUE(c.finished_objects().empty());
  look(0.108, 0.1);  // 8 mm and 6 deg from the first: no new place
  look(0.115, 0.5);  // again
  c.Decide(*b.bb->snapshot(), TwoCandidates(b));
  EXPECT_EQ(c.finished_objects().at(b.object), "no progress over its last 2 actions");
}

// Given a sensing action whose finding the data integration settles, the integration runs
// before anything else — before an operator's pending choice, in operator mode — and the
// sensing action's progress is what the object held after the integration.
TEST(ControllerTest, TheIntegrationSettlesASensingActionBeforeAnythingIsChosen) {
  Board b;
  SchedulingPolicy policy = Policy(b.rules);
  policy.progress_window = 1;
  Controller c(&b.rules, policy, Mode::kOperator);
  std::vector<Candidate> offered = TwoCandidates(b);
  Candidate fuse{"integration.fuse", "none", b.object, {"object.model"}};
  fuse.settles = true;
  ASSERT_TRUE(c.Choose(offered[0].knowledge_source, offered[0].target, "op", "mine").ok());
  const Choice sensing = c.Decide(*b.bb->snapshot(), offered);
  ASSERT_TRUE(sensing.run.has_value());
  EXPECT_EQ(sensing.chooser, "operator");
  // The sensing posts an estimate of something the object already holds...
  b.Post(b.object, "object.position", geometry::Vec3(0.1, 0.1, 0.004), sensing.run->sensor);
  c.Record(*sensing.run, {false, FailureKind::kNone, "", 1, 1.0}, *b.bb->snapshot());
  ASSERT_TRUE(c.Choose(offered[1].knowledge_source, offered[1].target, "op", "next").ok());
  offered.push_back(fuse);
  const Choice settle = c.Decide(*b.bb->snapshot(), offered);
  ASSERT_TRUE(settle.run.has_value());
  EXPECT_EQ(settle.run->knowledge_source, "integration.fuse");
  EXPECT_EQ(settle.chooser, "rules");
  EXPECT_TRUE(c.choice_pending());
  EXPECT_TRUE(c.finished_objects().empty());  // not judged before it is settled
  c.Record(*settle.run, {false, FailureKind::kNone, "", 0, 0.0}, *b.bb->snapshot());
  // ...so it made no progress, and the operator's choice is run next.
  EXPECT_EQ(c.finished_objects().at(b.object), "no progress over its last 1 actions");
  EXPECT_EQ(c.actions(), 1);
  offered.pop_back();
  c.Decide(*b.bb->snapshot(), offered);
  EXPECT_FALSE(c.choice_pending());
}

// The controller acts on the failure's kind, never on its words: a sensor fault worded any way
// counts against the sensor; words that look like one on another kind do not.
TEST(ControllerTest, TheFailureKindDecidesNotTheWords) {
  Board b;
  Controller c(&b.rules, Policy(b.rules));
  const std::vector<Candidate> both = TwoCandidates(b);
  Activation range{}, tactile{};
  for (const Activation& a : c.Rate(*b.bb->snapshot(), both).activations)
    (a.sensor == "range" ? range : tactile) = a;
  for (int i = 0; i < 3; ++i) {
    c.Record(tactile, {true, FailureKind::kNoReading, "sensor failed: but only in words", 0, 0.5},
             *b.bb->snapshot());
    c.Record(range,
             {true, FailureKind::kSensorFault, "the laser's controller gave no answer", 0, 0.5},
             *b.bb->snapshot());
  }
  EXPECT_TRUE(c.sensors().at("tactile").usable);
  EXPECT_EQ(c.sensors().at("tactile").failures, 0);
  EXPECT_FALSE(c.sensors().at("range").usable);
  EXPECT_EQ(c.sensors().at("range").reason,
            "failed 3 times in a row; last: the laser's controller gave no answer");
  // Words that say "unreachable" on a no-reading failure do not drop the activation at once.
  Controller d(&b.rules, Policy(b.rules));
  d.Record(range, {true, FailureKind::kNoReading, "unreachable: only in words", 0, 0.5},
           *b.bb->snapshot());
  EXPECT_EQ(d.Rate(*b.bb->snapshot(), both).activations.size(), 2u);
}

TEST(ControllerTest, AReloadReplacesTheRulesAndKeepsWhatTheControllerLearned) {
  Board b;
  Controller c(&b.rules, Policy(b.rules));
  ASSERT_TRUE(c.DisableSource("tactile.press_type", true, "op", "not today").ok());
  const Choice first = c.Decide(*b.bb->snapshot(), TwoCandidates(b));
  ASSERT_TRUE(first.run.has_value());
  for (int i = 0; i < 3; ++i)
    c.Record(*first.run, {true, FailureKind::kSensorFault, "sensor failed: no answer", 0, 1.0},
             *b.bb->snapshot());
  ASSERT_FALSE(c.sensors().at(first.run->sensor).usable);
  SchedulingPolicy edited = Policy(b.rules);
  edited.max_actions = 3;
  c.Reload(edited, "op");
  // The sensor health, the operator's overrides and the action count survive the reload; the
  // new limit applies at once.
  EXPECT_FALSE(c.sensors().at(first.run->sensor).usable);
  EXPECT_EQ(c.overrides().back().what, "reload rules");
  EXPECT_EQ(c.overrides().front().what, "disable tactile.press_type");
  EXPECT_EQ(c.Decide(*b.bb->snapshot(), TwoCandidates(b)).stop_reason,
            "action limit reached: 3 actions (rules/scheduling.json)");
}

}  // namespace
}  // namespace aex::scheduler
