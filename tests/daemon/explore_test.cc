// `aexd explore` on the scenes: every scene runs to a stop and writes a report of
// spec/report.md; the degraded cell of experiment 8 still finds its three larger objects.
#include "daemon/explore.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

namespace aex::daemon {
namespace {

const std::string kSource = AEX_SOURCE_DIR;

ExploreOptions Options(const std::string& scene) {
  ExploreOptions o;
  o.scene_path = kSource + "/scenes/" + scene;
  o.rules_dir = kSource + "/rules";
  o.plugin_dir = AEX_PLUGIN_DIR;
  return o;
}

nlohmann::json Report(const ExploreOptions& o) {
  Result<ExploreResult> r = Explore(o);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return r.ok() ? nlohmann::json::parse(r->report_json) : nlohmann::json();
}

TEST(ExploreTest, EveryScene1To8RunsToAStopWithAReport) {
  for (int i = 1; i <= 8; ++i) {
    const std::string scene = "experiment-" + std::to_string(i) + ".json";
    const nlohmann::json r = Report(Options(scene));
    ASSERT_TRUE(r.is_object()) << scene;
    EXPECT_EQ(r["format"], "aex-report/1");
    EXPECT_EQ(r["scene"], "experiment-" + std::to_string(i));
    EXPECT_EQ(r["stop_reason"], "nothing applicable is left") << scene;
    EXPECT_GT(r["actions"]["total"].get<int>(), 2) << scene;
    EXPECT_GT(r["time"]["robot_s"].get<double>(), 10.0) << scene;
    EXPECT_TRUE(r["missed_truth_objects"].empty()) << scene << ": " << r["missed_truth_objects"].dump();
    for (const auto& o : r["objects"]) {
      EXPECT_TRUE(o.contains("truth")) << scene;
      EXPECT_EQ(o["bbox"]["min"].size(), 3u);
    }
    std::cout << scene << ": " << r["actions"]["total"] << " actions (" << r["actions"]["failed"] << " failed), "
              << r["time"]["robot_s"].get<double>() << " s robot time, " << r["objects"].size() << " objects\n";
  }
}

TEST(ExploreTest, WithoutCameraAndWristTheLaserStillFindsTheThreeLargerObjectsOfScene8) {
  const nlohmann::json r = Report(Options("experiment-8.json"));
  EXPECT_TRUE(r["degraded"].contains("vision"));
  EXPECT_TRUE(r["degraded"].contains("force"));
  std::set<std::string> found;
  for (const auto& o : r["objects"]) found.insert(o["truth"]["id"]);
  for (const char* id : {"block_a", "block_b", "foam"}) EXPECT_TRUE(found.count(id)) << id;
  EXPECT_EQ(r["actions"]["by_sensor"].count("vision"), 0u);
  EXPECT_EQ(r["actions"]["by_knowledge_source"]["range.scan_workspace"], 1);
}

TEST(ExploreTest, DisablingASensorOnTheCommandLineDegradesToTheAlternate) {
  ExploreOptions o = Options("experiment-1.json");
  o.disabled = {"vision"};
  const nlohmann::json r = Report(o);
  EXPECT_EQ(r["degraded"]["vision"], "disabled on the command line");
  EXPECT_EQ(r["actions"]["by_knowledge_source"]["range.scan_workspace"], 1);
  EXPECT_EQ(r["objects"].size(), 1u);
  EXPECT_EQ(r["objects"][0]["truth"]["id"], "block");
}

TEST(ExploreTest, AFixedOrderIsReplayedAndThenStops) {
  ExploreOptions o = Options("experiment-7.json");
  const std::string order = ::testing::TempDir() + "/order.json";
  {
    std::ofstream(order) << R"({"format": "aex-order/1", "steps": [
      {"knowledge_source": "vision.localize_objects", "targets": "first"},
      {"knowledge_source": "range.centroid_height", "targets": "each"}]})";
  }
  o.order_path = order;
  const nlohmann::json r = Report(o);
  EXPECT_EQ(r["stop_reason"], "the fixed order is done");
  EXPECT_EQ(r["actions"]["by_knowledge_source"]["vision.localize_objects"], 1);
  EXPECT_EQ(r["actions"]["by_knowledge_source"]["range.centroid_height"], r["objects"].size());
}

TEST(ExploreTest, BadInputIsAClearError) {
  ExploreOptions o = Options("experiment-1.json");
  o.mode = "fast";
  EXPECT_EQ(Explore(o).status().message(), "unknown mode 'fast'; expected auto, operator or step");
  o.mode = "operator";
  EXPECT_NE(Explore(o).status().message().find("needs --order"), std::string::npos);
  o = Options("experiment-1.json");
  o.disabled = {"sonar"};
  EXPECT_EQ(Explore(o).status().message(), "--disable: unknown sensor 'sonar'; expected one of rules/sensors.json");
  o = Options("no-such-scene.json");
  EXPECT_FALSE(Explore(o).ok());
  o = Options("experiment-1.json");
  const std::string order = ::testing::TempDir() + "/bad-order.json";
  { std::ofstream(order) << R"({"format": "aex-order/1", "steps": [{"knowledge_source": "vision.look"}]})"; }
  o.order_path = order;
  EXPECT_NE(Explore(o).status().message().find("unknown knowledge source 'vision.look'"), std::string::npos);
}

}  // namespace
}  // namespace aex::daemon
