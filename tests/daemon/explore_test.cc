// `aexd explore` on the scenes: every scene runs to a stop and writes a report of
// docs/report-format.md; the degraded cell of experiment 8 still finds its three larger objects.
#include "daemon/explore.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <map>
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
    EXPECT_TRUE(r["missed_truth_objects"].empty())
        << scene << ": " << r["missed_truth_objects"].dump();
    for (const auto& o : r["objects"]) {
      EXPECT_TRUE(o.contains("truth")) << scene;
      EXPECT_EQ(o["bbox"]["min"].size(), 3u);
    }
    std::cout << scene << ": " << r["actions"]["total"] << " actions (" << r["actions"]["failed"]
              << " failed), " << r["time"]["robot_s"].get<double>() << " s robot time, "
              << r["objects"].size() << " objects\n";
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
  // Without the wrist the pad tells the foam by its give: compliant, the blocks rigid.
  EXPECT_GE(r["actions"]["by_knowledge_source"].value("tactile.compliance", 0), 3);
  for (const auto& o : r["objects"]) {
    if (o["truth"]["id"] == "foam") {
      EXPECT_EQ(o["category"], "compliant");
    } else if (o["truth"]["id"] == "block_a" || o["truth"]["id"] == "block_b") {
      EXPECT_EQ(o["category"], "convex") << o["truth"]["id"];
    }
  }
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

// "until_done" runs a step on a target again while it is offered: the views of experiment 1's
// block go on until every face of its model was measured; "each" takes one. The report lists
// the faces left unmeasured with why. A step with any other
// word for its targets is refused, naming it.
TEST(ExploreTest, AnUntilDoneStepRunsWhileItIsOffered) {
  const std::string order = ::testing::TempDir() + "/until-done.json";
  const auto run = [&](const std::string& views) {
    std::ofstream(order) << R"({"format": "aex-order/1", "steps": [
      {"knowledge_source": "vision.localize_objects", "targets": "first"},
      {"knowledge_source": "range.surface_count", "targets": "each"},
      {"knowledge_source": "range.surface_normal", "targets": "each"},
      {"knowledge_source": "range.view_faces", "targets": ")" +
                                views + R"("}]})";
    ExploreOptions o = Options("experiment-1.json");
    o.order_path = order;
    return Explore(o);
  };
  Result<ExploreResult> each = run("each"), until_done = run("until_done");
  ASSERT_TRUE(each.ok() && until_done.ok());
  const nlohmann::json once = nlohmann::json::parse(each->report_json),
                       all = nlohmann::json::parse(until_done->report_json);
  EXPECT_EQ(once["actions"]["by_knowledge_source"]["range.view_faces"], 1);
  EXPECT_GE(all["actions"]["by_knowledge_source"]["range.view_faces"].get<int>(), 2);
  // The truth's eight but the base on the table (no view looks at it; the side-surface
  // mechanism, not in this order, posts the table's plane for it).
  EXPECT_EQ(all["objects"][0]["features"]["surfaces"], 7);
  EXPECT_LT(once["objects"][0]["features"]["surfaces"].get<int>(), 7);
  // The report says which faces of the model no sensor measured, and why: after one view, those
  // no mechanism reached; after all of them, only the base on the table.
  const nlohmann::json& left = once["objects"][0]["unsensed"];
  ASSERT_FALSE(left.empty());
  for (const nlohmann::json& u : left) {
    EXPECT_EQ(once["objects"][0]["model"]["planes"][u["plane"].get<size_t>()]["status"],
              "bounding_box");
  }
  EXPECT_EQ(left.back()["reason"], "it rests on the table");
  EXPECT_EQ(left.front()["reason"], "no mechanism measured it");
  ASSERT_EQ(all["objects"][0]["unsensed"].size(), 1u);
  EXPECT_EQ(all["objects"][0]["unsensed"][0]["reason"], "it rests on the table");
  EXPECT_NE(run("often").status().message().find(
                "steps[3].targets: expected \"each\", \"first\" or \"until_done\", got \"often\""),
            std::string::npos)
      << run("often").status().message();
}

// Knowledge-source actions (the data integration's are not sensing).
int Sensing(const nlohmann::json& r) {
  return r["actions"]["total"].get<int>() -
         r["actions"]["by_knowledge_source"].value("integration.fuse", 0);
}

std::map<std::string, nlohmann::json> ByTruth(const nlohmann::json& r) {
  std::map<std::string, nlohmann::json> out;
  for (const auto& o : r["objects"]) out[o["truth"]["id"]] = o;
  return out;
}

nlohmann::json Features(const nlohmann::json& o) {
  nlohmann::json f = o["features"];
  return {f["surfaces"], f["vertices"], f["edges"], f["parallel_pairs"]};
}

TEST(ExploreTest, Experiment7sTwoOrderingsGiveTheSameModelFeatures) {
  std::map<std::string, nlohmann::json> runs;
  for (const char* order : {"experiment-7-by-task", "experiment-7-by-object"}) {
    ExploreOptions o = Options("experiment-7.json");
    o.order_path = kSource + "/scenes/orders/" + order + ".json";
    runs[order] = Report(o);
    ASSERT_EQ(runs[order]["stop_reason"], "the fixed order is done") << order;
    std::cout << order << ": " << Sensing(runs[order]) << " sensing actions, "
              << runs[order]["time"]["robot_s"].get<double>() << " s robot time\n";
  }
  const auto task = ByTruth(runs["experiment-7-by-task"]),
             object = ByTruth(runs["experiment-7-by-object"]);
  ASSERT_EQ(task.size(), 4u);
  ASSERT_EQ(object.size(), 4u);
  for (const auto& [id, o] : task) {
    EXPECT_EQ(Features(o), Features(object.at(id))) << id;
    std::cout << "  " << id << ": " << Features(o) << "\n";
  }
  // The blocks and the foam are whole models (6 surfaces, 8 vertices, 12 edges, 3 parallel pairs).
  for (const char* id : {"block_a", "block_b", "foam"})
    EXPECT_EQ(Features(task.at(id)), nlohmann::json({6, 8, 12, 3}));
  // The order changes the work, not the result: task by task the coarse scans come first and
  // make the camera's positions 3-D, so no centroid measurement is left to do.
  EXPECT_EQ(runs["experiment-7-by-task"]["actions"]["by_knowledge_source"].value(
                "range.centroid_height", 0),
            0);
  EXPECT_EQ(
      runs["experiment-7-by-object"]["actions"]["by_knowledge_source"]["range.centroid_height"], 4);
}

// Auto mode against the reference's fixed sequence (every task on every target in the order of
// section 5.3, scenes/orders/reference.json): fewer sensing actions over the eight scenes, and
// no less accuracy — the same features for every object the two model alike (give or take a
// split corner) unless auto's are the truth's, and volumes no more than 0.05 below
// (the thin ones have no solid model to compare, and a curved or concave one's features are
// noisy either way).
TEST(ExploreTest, AutoNeedsNoMoreActionsThanTheReferenceSequenceAtEqualAccuracy) {
  int auto_total = 0, reference_total = 0;
  for (int i = 1; i <= 8; ++i) {
    const std::string scene = "experiment-" + std::to_string(i) + ".json";
    const nlohmann::json a = Report(Options(scene));
    ExploreOptions o = Options(scene);
    o.order_path = kSource + "/scenes/orders/reference.json";
    const nlohmann::json f = Report(o);
    // Per scene at most one more (a measurement that failed by chance is tried again).
    EXPECT_LE(Sensing(a), Sensing(f) + 1) << scene;
    auto_total += Sensing(a);
    reference_total += Sensing(f);
    const auto ao = ByTruth(a), fo = ByTruth(f);
    EXPECT_EQ(ao.size(), fo.size()) << scene;
    for (const auto& [id, x] : ao) {
      if (!fo.count(id) || x["model"].is_null() || x["category"] == "thin") continue;
      const nlohmann::json& y = fo.at(id);
      // Auto may model more than the sequence does (it looks at the faces the sequence's
      // mechanisms leave unmeasured): never less well.
      EXPECT_GE(x["truth"]["errors"]["volume_iou"].get<double>(),
                y["truth"]["errors"]["volume_iou"].get<double>() - 0.05)
          << scene << " " << id;
      const bool as_truth = Features(x)[0] == x["truth"]["features"]["surfaces"] &&
                            Features(x)[1] == x["truth"]["features"]["vertices"];
      if (x["category"] == "convex" && y["category"] == "convex" && id != "foam_cylinder" &&
          !as_truth) {
        // The same surfaces and parallel pairs; a box corner may split into two vertices (one
        // more edge) when the noise of the planes meeting there lands badly, either way.
        const nlohmann::json fx = Features(x), fy = Features(y);
        EXPECT_EQ(fx[0], fy[0]) << scene << " " << id;
        EXPECT_EQ(fx[3], fy[3]) << scene << " " << id;
        EXPECT_LE(std::abs(fx[1].get<int>() - fy[1].get<int>()), 1) << scene << " " << id;
        EXPECT_LE(std::abs(fx[2].get<int>() - fy[2].get<int>()), 1) << scene << " " << id;
      }
    }
    std::printf("%s: auto %d sensing actions, %.0f s; reference sequence %d, %.0f s\n",
                scene.c_str(), Sensing(a), a["time"]["robot_s"].get<double>(), Sensing(f),
                f["time"]["robot_s"].get<double>());
  }
  EXPECT_LT(auto_total, reference_total);
  std::printf("scenes 1-8: auto %d sensing actions, the reference sequence %d (ratio %.2f)\n",
              auto_total, reference_total, static_cast<double>(auto_total) / reference_total);
}

// Given the database of a finished exploration, exploring it again resumes its session: no
// second workspace or objects, no action repeated, the same report; another scene's exploration
// is refused on it.
TEST(ExploreTest, ExploringAKeptDatabaseAgainResumesItsSession) {
  ExploreOptions o = Options("experiment-1.json");
  o.db_path = ::testing::TempDir() + "/aex-resume-" + std::to_string(::getpid()) + ".sqlite";
  std::remove(o.db_path.c_str());
  const nlohmann::json first = Report(o);
  const nlohmann::json again = Report(o);
  EXPECT_EQ(again["objects"].size(), first["objects"].size());
  EXPECT_EQ(again["actions"], first["actions"]);
  EXPECT_EQ(again["stop_reason"], "nothing applicable is left");
  ExploreOptions other = Options("experiment-2.json");
  other.db_path = o.db_path;
  EXPECT_NE(Explore(other).status().message().find("holds the exploration of 'experiment-1'"),
            std::string::npos);
  for (const char* suffix : {"", "-wal", "-shm", "-aexlock"})
    std::remove((o.db_path + suffix).c_str());
}

// The wrist's calibration on its fixture (section 4.3.2): the factors and the friction against
// the simulator's, and the reference's Table 4.3 — ten test faces, each from four touched
// points and from the corrected force — against the true normals.
TEST(CalibrateForceTest, TheFixtureGivesTheFactorsAndForceNormalsWithinAFewTenthsOfADegree) {
  ExploreOptions o = Options("calibration-force.json");
  o.db_path = ::testing::TempDir() + "/aex-calibrate-" + std::to_string(::getpid()) + ".sqlite";
  std::remove(o.db_path.c_str());
  Result<ExploreResult> r = CalibrateForce(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const nlohmann::json report = nlohmann::json::parse(r->report_json);
  const nlohmann::json& c = report["force_calibration"];
  std::printf("%s", CalibrationTable(r->report_json).c_str());
  EXPECT_EQ(c["state"], "calibrated");
  EXPECT_EQ(c["made_here"], true);
  EXPECT_GE(c["training_faces"].get<int>(), 10);
  EXPECT_GE(c["samples"].get<int>(), 20);
  const nlohmann::json& truth = c["truth"];
  // The factors to a per cent and a half (the mount's own small error, fitted with them, takes
  // some of their part); the normals they give are what counts.
  EXPECT_NEAR(c["scale"][0].get<double>(), truth["scale"][0].get<double>(), 0.015);
  EXPECT_NEAR(c["scale"][1].get<double>(), truth["scale"][1].get<double>(), 0.015);
  EXPECT_NEAR(c["friction_mu"].get<double>(), truth["friction_mu"].get<double>(), 0.02);
  EXPECT_LT(c["residual_deg"].get<double>(), 0.5);
  ASSERT_EQ(c["test"].size(), 10u);
  double force_sum = 0;
  for (const nlohmann::json& row : c["test"]) {
    ASSERT_TRUE(row.contains("truth")) << row.dump();
    EXPECT_LT(row["force_error_deg"].get<double>(), 3.0) << row.dump();  // the issue's aim
    force_sum += row["force_error_deg"].get<double>();
  }
  EXPECT_LT(force_sum / 10, 0.5);
  // Every frustum of the fixture is modelled whole on the way.
  for (const nlohmann::json& obj : report["objects"])
    EXPECT_EQ(obj["features"]["surfaces"], obj["truth"]["features"]["surfaces"]) << obj["id"];

  // The database keeps it, with its date, residual and the faces it used.
  ExploreOptions again = o;
  const nlohmann::json kept = nlohmann::json::parse(r->force_calibration_json);
  EXPECT_EQ(kept["format"], "aex-force-calibration/1");
  EXPECT_EQ(kept["date"], c["date"]);
  EXPECT_EQ(kept["training"].size(), 10u);
  EXPECT_EQ(kept["residual_deg"], c["residual_deg"]);
  const nlohmann::json resumed = Report(again);  // the same cell: resumed, not calibrated again
  EXPECT_EQ(resumed["force_calibration"]["date"], c["date"]);
  EXPECT_EQ(resumed["actions"]["by_knowledge_source"]["force.calibration"], 1);
  for (const char* suffix : {"", "-wal", "-shm", "-aexlock"})
    std::remove((o.db_path + suffix).c_str());

  // Carried into another cell, it corrects the wrist there: without the laser, scene 6's block
  // tops come from touches and, calibrated, from four pushes each as well.
  const std::string file =
      ::testing::TempDir() + "/aex-force-calibration-" + std::to_string(::getpid()) + ".json";
  std::ofstream(file) << r->force_calibration_json;
  const auto tops = [&](const std::string& calibration) {
    ExploreOptions e = Options("experiment-6.json");
    e.disabled = {"range"};
    e.force_calibration_path = calibration;
    const nlohmann::json rep = Report(e);
    double worst = 0;
    for (const nlohmann::json& obj : rep["objects"]) {
      if (obj["truth"]["id"] == "block_a" || obj["truth"]["id"] == "block_b")
        worst = std::max(worst, obj["truth"]["errors"]["normal_deg_max"].get<double>());
    }
    return std::pair{rep["force_calibration"], worst};
  };
  const auto [uncalibrated, touched_only] = tops("");
  const auto [calibrated, with_force] = tops(file);
  EXPECT_EQ(uncalibrated["state"], "uncalibrated");
  EXPECT_EQ(calibrated["state"], "calibrated");
  EXPECT_EQ(calibrated["made_here"], false);
  std::printf("scene 6 block tops without the laser: %.2f deg touched only, %.2f calibrated\n",
              touched_only, with_force);
  EXPECT_LT(with_force, touched_only);
  EXPECT_LT(with_force, 0.3);

  // Old: reported stale, and the wrist rated as uncalibrated.
  nlohmann::json old = kept;
  old["date"] = "2026-01-02T03:04:05Z";
  std::ofstream(file) << old.dump();
  EXPECT_EQ(tops(file).first["state"], "stale");
  EXPECT_NE(tops(file).first["why"].get<std::string>().find("days old, beyond the 30 days"),
            std::string::npos);
  // Broken: refused with the file and what is wrong.
  old.erase("friction_mu");
  std::ofstream(file) << old.dump();
  ExploreOptions bad = Options("experiment-6.json");
  bad.force_calibration_path = file;
  EXPECT_EQ(Explore(bad).status().message(),
            file + ": calibration: 'friction_mu' must be a number");
  std::remove(file.c_str());
}

TEST(ExploreTest, BadInputIsAClearError) {
  ExploreOptions o = Options("experiment-1.json");
  o.mode = "fast";
  EXPECT_EQ(Explore(o).status().message(), "unknown mode 'fast'; expected auto, operator or step");
  o.mode = "operator";
  EXPECT_NE(Explore(o).status().message().find("needs --order"), std::string::npos);
  o = Options("experiment-1.json");
  o.disabled = {"sonar"};
  EXPECT_EQ(Explore(o).status().message(),
            "unknown sensor 'sonar' to disable; expected one of rules/sensors.json");
  o = Options("no-such-scene.json");
  EXPECT_FALSE(Explore(o).ok());
  o = Options("experiment-1.json");
  const std::string order = ::testing::TempDir() + "/bad-order.json";
  {
    std::ofstream(order)
        << R"({"format": "aex-order/1", "steps": [{"knowledge_source": "vision.look"}]})";
  }
  o.order_path = order;
  EXPECT_NE(Explore(o).status().message().find("unknown knowledge source 'vision.look'"),
            std::string::npos);
}

}  // namespace
}  // namespace aex::daemon
