// `aexd explore` under faults and interventions: each fault mode of the scene format
// (unavailable, fails_after, dropout, timeout) degrades the exploration instead of stopping
// it, and the report says what was degraded; a rules reload, an override between choosing and
// running, and an abort while an action runs each have a well-defined result.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "daemon/explore.h"
#include "drivers/devices.h"
#include "scheduler/controller.h"

namespace aex::daemon {
namespace {

using nlohmann::json;
const std::string kSource = AEX_SOURCE_DIR;

// Scene 6 (two blocks, the foam, the key) with these faults, written to a temporary file.
ExploreOptions WithFaults(const json& faults, const std::string& name) {
  std::ifstream in(kSource + "/scenes/experiment-6.json");
  json scene = json::parse(in);
  scene["faults"] = faults;
  ExploreOptions o;
  o.scene_path = ::testing::TempDir() + "/" + name + ".json";
  std::ofstream(o.scene_path) << scene.dump(2);
  o.rules_dir = kSource + "/rules";
  o.plugin_dir = AEX_PLUGIN_DIR;
  return o;
}

json Explored(const ExploreOptions& o, std::string* summary = nullptr) {
  Result<ExploreResult> r = Explore(o);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  if (!r.ok()) return json();
  if (summary != nullptr) *summary = r->summary;
  return json::parse(r->report_json);
}

int Count(const json& report, const std::string& ks) {
  return report["actions"]["by_knowledge_source"].value(ks, 0);
}

// Objects found, by their truth ids.
std::set<std::string> Found(const json& report) {
  std::set<std::string> out;
  for (const json& o : report["objects"]) {
    if (o.contains("truth")) out.insert(o["truth"]["id"].get<std::string>());
  }
  return out;
}

const std::set<std::string> kAll = {"block_a", "block_b", "foam", "key"};

TEST(ExploreDegradationTest, FaultFreeBaseline) {
  const json r = Explored(WithFaults(json::array(), "fault-free"));
  EXPECT_EQ(r["stop_reason"], "nothing applicable is left");
  EXPECT_TRUE(r["degraded"].empty()) << r["degraded"].dump();
  EXPECT_EQ(Found(r), kAll);
  EXPECT_EQ(Count(r, "range.surface_count"), 4);
  EXPECT_EQ(r["actions"]["failed"], 0);
}

TEST(ExploreDegradationTest, AnUnavailableLaserLeavesVisionAndTheWristToFindAndTouchEveryObject) {
  const json r =
      Explored(WithFaults({{{"sensor", "range"}, {"mode", "unavailable"}}}, "range-unavailable"));
  EXPECT_EQ(r["stop_reason"], "nothing applicable is left");
  EXPECT_EQ(r["degraded"]["range"], "the device reports unavailable: unavailable from the start");
  EXPECT_EQ(r["actions"]["by_sensor"].value("range", 0), 0);
  EXPECT_EQ(Found(r), kAll);
  // The wrist takes over what it can: each object's top from four touches (within 1 deg), the
  // height of its box, its stiffness — a coarse model closed by the box, and the categories.
  EXPECT_GE(r["actions"]["by_sensor"].value("force", 0), 8);
  std::map<std::string, std::string> category;
  for (const json& o : r["objects"]) {
    category[o["truth"]["id"]] = o["category"];
    if (o["truth"]["id"] == "key") {
      // The thin key: no solid, its composite tactile imprint instead (pressed from the
      // camera's position and the height the wrist found: within 20 %, 5 % with the laser).
      EXPECT_TRUE(o["model"].is_null());
      ASSERT_FALSE(o["imprint"].is_null());
      EXPECT_LT(o["truth"]["errors"]["imprint_area_rel"].get<double>(), 0.2);
      continue;
    }
    ASSERT_FALSE(o["model"].is_null()) << o["truth"]["id"];
    EXPECT_LT(o["truth"]["errors"]["normal_deg_max"].get<double>(), 1.0) << o["truth"]["id"];
  }
  EXPECT_EQ(category["foam"], "compliant");
  EXPECT_EQ(category["block_a"], "convex");
  EXPECT_EQ(category["block_b"], "convex");
  EXPECT_EQ(category["key"], "thin");
}

TEST(ExploreDegradationTest, ALaserThatFailsAfterSixUsesIsUnusableAtOnceAndTheRestGoesOn) {
  std::string summary;
  const json r =
      Explored(WithFaults({{{"sensor", "range"}, {"mode", "fails_after"}, {"actions", 6}}},
                          "range-fails-after"),
               &summary);
  EXPECT_EQ(r["stop_reason"], "nothing applicable is left") << summary;
  EXPECT_EQ(r["degraded"]["range"], "the device reports failed: failed after 6 uses");
  // The first surface count makes more than six line scans: it fails, and the device's own
  // report takes the laser off the agenda without two more failed tries.
  EXPECT_EQ(r["actions"]["failed"], 1) << summary;
  EXPECT_EQ(r["actions"]["by_sensor"]["range"], 1);
  EXPECT_EQ(Found(r), kAll);
}

TEST(ExploreDegradationTest, OccasionalTimeoutsAreRetriedAndTheExplorationCompletes) {
  std::string summary;
  const json r =
      Explored(WithFaults({{{"sensor", "range"}, {"mode", "timeout"}, {"probability", 0.2}}},
                          "range-timeouts"),
               &summary);
  EXPECT_EQ(r["stop_reason"], "nothing applicable is left") << summary;
  const std::string why = r["degraded"].value("range", "");
  EXPECT_NE(why.find("timeouts"), std::string::npos) << why;
  EXPECT_EQ(Count(r, "range.surface_count"), 4) << summary;
  EXPECT_EQ(Found(r), kAll);
  int modelled = 0, imprinted = 0;
  for (const json& o : r["objects"])
    modelled += !o["model"].is_null(), imprinted += !o["imprint"].is_null();
  EXPECT_EQ(modelled, 3) << summary;   // the blocks and the foam
  EXPECT_EQ(imprinted, 1) << summary;  // the key
}

TEST(ExploreDegradationTest, ALaserThatNeverAnswersIsDroppedAfterThreeFailedActions) {
  std::string summary;
  const json r =
      Explored(WithFaults({{{"sensor", "range"}, {"mode", "timeout"}, {"probability", 1.0}}},
                          "range-silent"),
               &summary);
  EXPECT_EQ(r["stop_reason"], "nothing applicable is left") << summary;
  const std::string why = r["degraded"].value("range", "");
  EXPECT_EQ(why.rfind("failed 3 times in a row; last: sensor failed: timed out", 0), 0u) << why;
  EXPECT_EQ(r["actions"]["by_sensor"]["range"], 3);
  EXPECT_EQ(r["actions"]["failed"], 3);
  EXPECT_EQ(Found(r), kAll);  // vision found them before
}

TEST(ExploreDegradationTest, DropoutsLeaveTheLaserUsableAndReported) {
  std::string summary;
  const json r =
      Explored(WithFaults({{{"sensor", "range"}, {"mode", "dropout"}, {"probability", 0.3}}},
                          "range-dropout"),
               &summary);
  EXPECT_EQ(r["stop_reason"], "nothing applicable is left") << summary;
  EXPECT_EQ(r["degraded"].value("range", ""), "the device reports degraded: readings drop out");
  EXPECT_EQ(Found(r), kAll);
  // The faces are still measured, if on smaller patches: every larger object's model planes
  // within 3 degrees (0.3 to 0.9 without dropouts), its volume still overlapping the truth.
  for (const json& o : r["objects"]) {
    if (o["truth"]["id"] == "key") continue;
    ASSERT_FALSE(o["model"].is_null()) << o["truth"]["id"];
    EXPECT_LT(o["truth"]["errors"]["normal_deg_max"].get<double>(), 3.0) << o["truth"]["id"];
    EXPECT_GT(o["truth"]["errors"]["volume_iou"].get<double>(), 0.9) << o["truth"]["id"];
  }
  std::cout << "dropout 0.3: " << r["actions"]["total"] << " actions, " << r["actions"]["failed"]
            << " failed\n";
}

TEST(ExploreDegradationTest, AFailingCameraGivesWayToTheWorkspaceScan) {
  const json r = Explored(WithFaults(
      {{{"sensor", "vision"}, {"mode", "fails_after"}, {"actions", 0}}}, "vision-fails"));
  EXPECT_EQ(r["stop_reason"], "nothing applicable is left");
  EXPECT_EQ(r["degraded"]["vision"], "the device reports failed: failed after 0 uses");
  EXPECT_EQ(Count(r, "range.scan_workspace"), 1);
  for (const char* id : {"block_a", "block_b", "foam"}) EXPECT_TRUE(Found(r).count(id)) << id;
}

TEST(ExploreDegradationTest, DeadTaxelsLeaveTheKeysImprintWhole) {
  const json r = Explored(WithFaults(
      {{{"sensor", "tactile"}, {"mode", "dead_taxels"}, {"fraction", 0.15}}}, "dead-taxels"));
  EXPECT_EQ(r["stop_reason"], "nothing applicable is left");
  EXPECT_EQ(r["degraded"].value("tactile", ""),
            "the device reports degraded: 15 % of the taxels are dead");
  // Half a pad of overlap reads most places twice: the holes of one press are filled by the next.
  for (const json& o : r["objects"]) {
    if (o["truth"]["id"] != "key") continue;
    ASSERT_FALSE(o["imprint"].is_null());
    EXPECT_LT(o["truth"]["errors"]["imprint_area_rel"].get<double>(), 0.15);
    std::cout << "dead taxels 15 %: the key's imprint area off by "
              << 100 * o["truth"]["errors"]["imprint_area_rel"].get<double>() << " %\n";
  }
}

// --- Interventions -------------------------------------------------------------------------

// An abort between choosing and running: the check just before the run sees it, the chosen
// action is not run at all, and the exploration stops with the abort's reason. (An abort while
// an action runs — the arm stopped under it — fails that action "aborted":
// EngineTest.AFailedActionIsCommittedWithItsKind.)
TEST(ExploreInterventionTest, AnAbortBeforeTheRunStopsTheExplorationWithoutRunningTheChosenAction) {
  ExploreOptions o = WithFaults(json::array(), "abort");
  o.intervene = [](Intervention& in) {
    if (in.chosen != nullptr && in.actions == 2) {
      ASSERT_EQ(in.chosen->sensor, "range");
      in.controller->Abort("test", "stop now");
      in.arm->Stop();
    }
  };
  std::string summary;
  const json r = Explored(o, &summary);
  EXPECT_EQ(r["stop_reason"], "aborted by the operator: test: stop now");
  EXPECT_EQ(r["actions"]["failed"], 0);
  EXPECT_NE(summary.find("no longer holds (aborted); deciding again"), std::string::npos)
      << summary;
  EXPECT_EQ(r["actions"]["by_sensor"]["range"], 1);  // the one done before
}

TEST(ExploreInterventionTest, AnOverrideBetweenChoosingAndRunningIsSeenByTheCheckBeforeTheRun) {
  ExploreOptions o = WithFaults(json::array(), "ban-before-run");
  int banned_at = -1;
  o.intervene = [&banned_at](Intervention& in) {
    if (in.chosen != nullptr && in.chosen->sensor == "range" && banned_at < 0) {
      banned_at = in.actions;
      ASSERT_TRUE(in.controller->BanSensor("range", true, "test", "no laser today").ok());
    }
  };
  std::string summary;
  const json r = Explored(o, &summary);
  EXPECT_EQ(banned_at, 1);  // right after the camera's look
  EXPECT_NE(summary.find("no longer holds (the operator banned sensor range"), std::string::npos)
      << summary;
  EXPECT_EQ(r["actions"]["by_sensor"].value("range", 0), 0);
  EXPECT_EQ(r["stop_reason"], "nothing applicable is left");
}

TEST(ExploreInterventionTest, ARulesReloadOnRequestAppliesTheNewRulesAndABadFileKeepsTheOld) {
  // A copy of the rules to edit while the exploration runs.
  const std::filesystem::path rules = std::filesystem::path(::testing::TempDir()) / "reload-rules";
  std::filesystem::remove_all(rules);
  std::filesystem::copy(kSource + "/rules", rules);
  ExploreOptions o = WithFaults(json::array(), "reload");
  o.rules_dir = rules.string();
  const json baseline = Explored(o);
  ASSERT_EQ(Count(baseline, "range.surface_type"), 4);
  ASSERT_EQ(Count(baseline, "range.surface_normal"), 3);  // the key, thin, gets none

  std::ifstream in(rules / "scheduling.json");
  json policy = json::parse(in);
  in.close();
  o.intervene = [&](Intervention& i) {
    if (i.chosen != nullptr) return;
    if (i.actions == 1) {  // after the camera: no surface types from now on
      json edited = policy;
      edited["rules"].push_back({{"name", "no-types"},
                                 {"about", "the operator wants no surface types"},
                                 {"when", {{"knowledge_source", "range.surface_type"}}},
                                 {"exclude", true}});
      std::ofstream(rules / "scheduling.json") << edited.dump(2);
      i.reload = true;
    } else if (i.actions == 3) {  // a file with a mistake: refused, the rules in force stay
      std::ofstream(rules / "scheduling.json") << "{\"format\": \"aex-scheduling/1\", \"rules\": [";
      i.reload = true;
    }
  };
  const json r = Explored(o);
  ASSERT_EQ(r["reloads"].size(), 2u);
  EXPECT_EQ(r["reloads"][0]["ok"], true) << r["reloads"].dump();
  EXPECT_EQ(r["reloads"][1]["ok"], false);
  EXPECT_NE(r["reloads"][1]["error"].get<std::string>().find("scheduling.json"), std::string::npos);
  EXPECT_EQ(Count(r, "range.surface_type"), 0);
  // The rest of the agenda is as it was.
  EXPECT_EQ(Count(r, "range.surface_normal"), Count(baseline, "range.surface_normal"));
  EXPECT_EQ(r["stop_reason"], "nothing applicable is left");
}

}  // namespace
}  // namespace aex::daemon
