#include "drivers/sim/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "drivers/sim/profiles.h"
#include "geometry/angles.h"

namespace aex::drivers::sim {
namespace {

const std::string kSource = AEX_SOURCE_DIR;

ProfileKeys Keys() {
  auto keys = LoadProfileKeys(kSource + "/rules/sensor_profiles.json");
  EXPECT_TRUE(keys.ok()) << keys.status().ToString();
  return *keys;
}

struct Expected {
  const char* id;
  int surfaces, vertices, edges, parallel_pairs;
};

void ExpectScene(const std::string& name, std::vector<Expected> objects, size_t faults = 0) {
  Result<Scene> scene = LoadSceneFile(kSource + "/scenes/" + name + ".json", Keys());
  ASSERT_TRUE(scene.ok()) << scene.status().ToString();
  EXPECT_EQ(scene->name, name);
  EXPECT_FALSE(scene->description.empty());
  ASSERT_EQ(scene->objects.size(), objects.size()) << name;
  EXPECT_EQ(scene->faults.size(), faults);
  for (size_t i = 0; i < objects.size(); ++i) {
    Result<TruthObject> t = GroundTruth(scene->objects[i]);
    ASSERT_TRUE(t.ok()) << t.status().ToString();
    EXPECT_EQ(t->id, objects[i].id);
    EXPECT_EQ(t->surfaces, objects[i].surfaces) << name << " " << t->id;
    EXPECT_EQ(t->vertices, objects[i].vertices) << name << " " << t->id;
    EXPECT_EQ(t->edges, objects[i].edges) << name << " " << t->id;
    EXPECT_EQ(t->parallel_pairs, objects[i].parallel_pairs) << name << " " << t->id;
    EXPECT_TRUE(t->polyhedron.IsClosed()) << name << " " << t->id;
    // The description states the truth it reproduces.
    EXPECT_NE(scene->description.find(std::to_string(objects[i].surfaces) + " surfaces"),
              std::string::npos)
        << name << ": " << scene->description;
  }
}

TEST(SceneFilesTest, EveryExperimentLoadsWithTheTruthItsDescriptionStates) {
  ExpectScene("experiment-1", {{"block", 8, 10, 16, 0}});
  ExpectScene("experiment-2", {{"house", 7, 10, 15, 2}});
  ExpectScene("experiment-3", {{"step_block", 9, 14, 21, 4}});
  ExpectScene("experiment-4", {{"key", 13, 28, 42, 12}, {"wrench", 12, 24, 36, 22}});
  ExpectScene("experiment-5", {{"foam_box", 6, 8, 12, 3}, {"foam_cylinder", 26, 48, 72, 13}});
  const std::vector<Expected> cell = {{"block_a", 6, 8, 12, 3},
                                      {"block_b", 6, 8, 12, 3},
                                      {"foam", 6, 8, 12, 3},
                                      {"key", 13, 28, 42, 12}};
  ExpectScene("experiment-6", cell);
  ExpectScene("experiment-7", cell);
  ExpectScene("experiment-8", cell, 2);
}

TEST(SceneFilesTest, PoseConventionAndMaterials) {
  Result<Scene> s = LoadSceneFile(kSource + "/scenes/experiment-6.json", Keys());
  ASSERT_TRUE(s.ok());
  // R = Rz(yaw) Ry(pitch) Rx(roll): block_a is turned 20 degrees about z at (0.07, 0.075).
  const SceneObject& a = s->objects[0];
  EXPECT_NEAR(a.pose.rpy().z(), geometry::Radians(20), 1e-12);
  Result<TruthObject> t = GroundTruth(a);
  EXPECT_NEAR(t->volume_m3, 0.05 * 0.04 * 0.03, 1e-12);
  EXPECT_TRUE(t->centroid.isApprox(Vec3(0.07, 0.075, 0.015), 1e-9));
  EXPECT_TRUE(s->objects[2].compliant);
  EXPECT_EQ(s->objects[2].stiffness_n_per_m, 3800);
  EXPECT_FALSE(s->objects[0].compliant);
  EXPECT_EQ(s->objects[1].albedo, 0.75);
  EXPECT_EQ(s->objects[0].albedo, 0.8);  // the default
  EXPECT_EQ(s->seed, 1u);
}

// A minimal valid scene to break one piece at a time.
nlohmann::json Base() {
  return nlohmann::json::parse(R"({
    "format": "aex-scene/1", "name": "t",
    "workspace": {"min": [0, 0, 0], "max": [0.3, 0.3, 0.2]},
    "objects": [{"id": "a", "shape": {"type": "box", "size": [0.04, 0.04, 0.03]},
                 "pose": {"position": [0.1, 0.1, 0], "rpy_deg": [0, 0, 0]}}]})");
}

std::string ErrorOf(const nlohmann::json& j) {
  Result<Scene> s = ParseScene(j.dump(), "t.json", Keys());
  EXPECT_FALSE(s.ok()) << j.dump();
  return s.ok() ? "" : s.status().message();
}

TEST(SceneErrorsTest, EveryMistakeNamesItsKeyPath) {
  ASSERT_TRUE(ParseScene(Base().dump(), "t.json", Keys()).ok());
  for (const char* key : {"format", "name", "workspace", "objects"}) {
    auto j = Base();
    j.erase(key);
    EXPECT_EQ(ErrorOf(j), std::string("t.json: missing required key '") + key + "'");
  }
  for (const char* key : {"id", "shape", "pose"}) {
    auto j = Base();
    j["objects"][0].erase(key);
    EXPECT_EQ(ErrorOf(j), std::string("t.json: objects[0]: missing required key '") + key + "'");
  }
  auto j = Base();
  j["colour"] = "red";
  EXPECT_NE(ErrorOf(j).find("t.json: colour: unknown key; expected one of "), std::string::npos);
  j = Base();
  j["objects"][0]["shape"]["size"] = "big";
  EXPECT_EQ(ErrorOf(j),
            "t.json: objects[0].shape.size: expected an array of 3 numbers, got \"big\"");
  j = Base();
  j["lighting"] = 2;
  EXPECT_EQ(ErrorOf(j), "t.json: lighting: expected a number from 0 to 1, got 2");
  j = Base();
  j["objects"][0]["pose"]["rpy_deg"] = {0, 0};
  EXPECT_EQ(ErrorOf(j),
            "t.json: objects[0].pose.rpy_deg: expected an array of 3 numbers, got [0,0]");
  j = Base();
  j["objects"][0]["shape"] = {{"type", "sphere"}};
  EXPECT_NE(ErrorOf(j).find("objects[0].shape.type: unknown shape type 'sphere'"),
            std::string::npos);
  j = Base();
  j["objects"][0]["material"] = "jelly";
  EXPECT_EQ(ErrorOf(j),
            "t.json: objects[0].material: expected \"rigid\" or \"compliant\", got \"jelly\"");
  j = Base();
  j["format"] = "aex-scene/2";
  EXPECT_EQ(ErrorOf(j), "t.json: format: expected \"aex-scene/1\"");
  EXPECT_NE(ParseScene("{ nope", "t.json", Keys()).status().message().find("t.json:1:"),
            std::string::npos);
}

TEST(SceneErrorsTest, GeometryMistakes) {
  auto j = Base();
  j["objects"][0]["shape"] = nlohmann::json::parse(
      R"({"type": "prism", "polygon": [[0,0],[0.04,0.04],[0.04,0],[0,0.04]], "height": 0.01})");
  EXPECT_EQ(ErrorOf(j),
            "t.json: objects[0].shape.polygon: the polygon crosses itself or is degenerate; "
            "expected a simple polygon");
  j["objects"][0]["shape"]["polygon"] =
      nlohmann::json::parse("[[0,0],[0,0.04],[0.04,0.04],[0.04,0]]");
  EXPECT_EQ(
      ErrorOf(j),
      "t.json: objects[0].shape.polygon: the polygon runs clockwise; expected counter-clockwise");
  j = Base();
  j["objects"][0]["shape"] = nlohmann::json::parse(
      R"({"type": "halfspaces", "planes": [[0,0,-1,0],[0,0,1,0.02],[1,0,0,0.02],[-1,0,0,0.02]]})");
  EXPECT_EQ(ErrorOf(j),
            "t.json: objects[0].shape: the half-spaces leave the shape unbounded; expected them to "
            "enclose a solid");
  j = Base();
  j["objects"][0]["pose"]["position"] = {0.1, 0.1, -0.01};
  EXPECT_NE(ErrorOf(j).find("objects[0]: sinks 10.0"), std::string::npos) << ErrorOf(j);
  j = Base();
  j["objects"][0]["pose"]["position"] = {0.1, 0.1, 0.02};
  EXPECT_NE(ErrorOf(j).find("objects[0]: does not rest on the table"), std::string::npos);
  j = Base();
  j["objects"][0]["pose"]["position"] = {0.29, 0.1, 0};
  EXPECT_EQ(ErrorOf(j), "t.json: objects[0]: reaches outside the workspace");
  j = Base();
  j["objects"].push_back(j["objects"][0]);
  j["objects"][1]["id"] = "b";
  j["objects"][1]["pose"]["position"] = {0.12, 0.1, 0};
  EXPECT_EQ(ErrorOf(j),
            "t.json: objects[1]: overlaps objects[0] (a); expected objects apart from each other");
  j["objects"][1]["id"] = "a";
  EXPECT_EQ(ErrorOf(j), "t.json: objects[1].id: 'a' is used twice; ids must be unique");
}

TEST(SceneErrorsTest, FaultsAndOverrides) {
  auto j = Base();
  j["faults"] = nlohmann::json::parse(R"([{"sensor": "vision", "mode": "melts"}])");
  EXPECT_NE(ErrorOf(j).find("faults[0].mode: unknown fault mode 'melts'"), std::string::npos);
  j["faults"] = nlohmann::json::parse(R"([{"sensor": "sonar", "mode": "unavailable"}])");
  EXPECT_NE(ErrorOf(j).find("faults[0].sensor: unknown sensor 'sonar'"), std::string::npos);
  j["faults"] =
      nlohmann::json::parse(R"([{"sensor": "range", "mode": "dead_taxels", "fraction": 0.1}])");
  EXPECT_EQ(ErrorOf(j), "t.json: faults[0].sensor: dead_taxels applies to \"tactile\" only");
  j["faults"] = nlohmann::json::parse(
      R"([{"object": "zz", "mode": "dislodge", "force_n": 5, "shift_m": [0.01, 0, 0]}])");
  EXPECT_EQ(ErrorOf(j), "t.json: faults[0].object: no object has the id 'zz'");
  j["faults"] =
      nlohmann::json::parse(R"([{"sensor": "range", "mode": "dropout", "probability": 1.5}])");
  EXPECT_EQ(ErrorOf(j), "t.json: faults[0].probability: expected a number from 0 to 1, got 1.5");
  j = Base();
  j["sensors"] = nlohmann::json::parse(R"({"tactile": {"loudness": 3.0}})");
  EXPECT_NE(ErrorOf(j).find("t.json: sensors.tactile.loudness: unknown key; expected one of "),
            std::string::npos);
  j["sensors"] = nlohmann::json::parse(R"({"sonar": {}})");
  EXPECT_NE(
      ErrorOf(j).find(
          "t.json: sensors.sonar: unknown key; expected one of force, range, tactile, vision"),
      std::string::npos);
  j["sensors"] =
      nlohmann::json::parse(R"({"tactile": {"pitch_m": 0.002}, "range": {"noise_m": 0.0001}})");
  j["robot"] = nlohmann::json::parse(R"({"max_tilt_deg": 45})");
  j["faults"] =
      nlohmann::json::parse(R"([{"sensor": "tactile", "mode": "dead_taxels", "fraction": 0.05},
      {"sensor": "range", "mode": "fails_after", "actions": 12},
      {"object": "a", "mode": "dislodge", "force_n": 5, "shift_m": [0.01, 0, 0]}])");
  Result<Scene> s = ParseScene(j.dump(), "t.json", Keys());
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->sensors["tactile"]["pitch_m"], 0.002);
  EXPECT_EQ(s->robot["max_tilt_deg"], 45);
  EXPECT_EQ(s->faults[1].actions, 12);
  EXPECT_EQ(s->faults[2].shift_m, Vec3(0.01, 0, 0));
}

// What a file may ask for is limited, each limit named (each of these once hung
// the loader or crashed the simulator).
TEST(SceneErrorsTest, WhatAFileMayAskForIsLimited) {
  nlohmann::json j = Base();
  nlohmann::json& shape = j["objects"][0]["shape"];
  shape = {{"type", "convex"}, {"vertices", nlohmann::json::array()}};
  for (int i = 0; i < 400; ++i) {
    const double a = i * 0.1, z = 0.03 * (i % 7) / 6.0;
    shape["vertices"].push_back({0.02 * std::cos(a), 0.02 * std::sin(a), z});
  }
  EXPECT_EQ(ErrorOf(j),
            "t.json: objects[0].shape.vertices: 400 points; a convex shape may have at most 64");
  shape = {{"type", "prism"}, {"polygon", nlohmann::json::array()}, {"height", 0.01}};
  for (int i = 0; i < 1000; ++i) {
    const double a = 2 * M_PI * i / 1000;
    shape["polygon"].push_back({0.02 * std::cos(a), 0.02 * std::sin(a)});
  }
  EXPECT_EQ(
      ErrorOf(j),
      "t.json: objects[0].shape.polygon: 1000 points; a prism's polygon may have at most 256");
  shape = {{"type", "union"}, {"parts", nlohmann::json::array()}};
  for (int i = 0; i < 17; ++i) {
    shape["parts"].push_back({{"type", "box"},
                              {"size", {0.01, 0.01, 0.01}},
                              {"pose", {{"position", {0.0, 0.0, 0.0}}, {"rpy_deg", {0, 0, 0}}}}});
  }
  EXPECT_EQ(ErrorOf(j),
            "t.json: objects[0].shape: 17 parts; an object may be the union of at most 16");
  j = Base();
  for (int i = 0; i < 32; ++i) j["objects"].push_back(j["objects"][0]);
  EXPECT_EQ(ErrorOf(j), "t.json: objects: 33 objects; a scene may have at most 32");
  j = Base();
  j["objects"][0]["pose"]["position"] = {100.0, 0.1, 0.0};
  EXPECT_EQ(
      ErrorOf(j),
      "t.json: objects[0].pose.position: (100, 0.1, 0) is more than 0.5 m outside the workspace; "
      "expected the object in it (workspace.min to workspace.max)");
}

// Every sensor and robot override within the profile's sane range; a count is an integer.
TEST(SceneErrorsTest, OverridesOutsideTheirSaneRangeAreRefused) {
  struct Case {
    const char* section;
    const char* key;
    nlohmann::json value;
    const char* expected;
  };
  const Case cases[] = {
      {"robot", "speed_m_s", 0, "robot.speed_m_s: expected a number from 0.001 to 5, got 0"},
      {"robot", "speed_m_s", -1, "robot.speed_m_s: expected a number from 0.001 to 5, got -1"},
      {"robot", "repeatability_m", -0.001,
       "robot.repeatability_m: expected a number from 0 to 0.01, got -0.001"},
      {"robot", "tool_radius_m", -0.02,
       "robot.tool_radius_m: expected a number from 0.001 to 0.2, got -0.02"},
      {"robot", "speed_m_s", "fast", "robot.speed_m_s: expected a number, got string \"fast\""},
      {"vision", "width_px", -5,
       "sensors.vision.width_px: expected an integer from 16 to 8192, got -5"},
      {"vision", "width_px", 1e9,
       "sensors.vision.width_px: expected an integer from 16 to 8192, got 1000000000.0"},
      {"vision", "focal_px", 0,
       "sensors.vision.focal_px: expected a number from 10 to 100000, got 0"},
      {"tactile", "rows", 0, "sensors.tactile.rows: expected an integer from 1 to 256, got 0"},
      {"tactile", "rows", 10.5,
       "sensors.tactile.rows: expected an integer from 1 to 256, got 10.5"},
      {"tactile", "pitch_m", 0,
       "sensors.tactile.pitch_m: expected a number from 0.0001 to 0.05, got 0"},
      {"range", "noise_m", -1e-5,
       "sensors.range.noise_m: expected a number from 0 to 0.01, got -1e-05"},
  };
  for (const Case& c : cases) {
    nlohmann::json j = Base();
    if (std::string(c.section) == "robot") {
      j["robot"][c.key] = c.value;
    } else {
      j["sensors"][c.section][c.key] = c.value;
    }
    EXPECT_EQ(ErrorOf(j), std::string("t.json: ") + c.expected);
  }
}

// Settings sane alone but not together, and a profiles file that lacks a setting or has a bad one.
TEST(SceneErrorsTest, AnInvertedReachAndABadProfilesFileAreRefused) {
  nlohmann::json j = Base();
  j["robot"] = {{"reach_min_m", 1.2}, {"reach_max_m", 1.0}};
  Result<Scene> scene = ParseScene(j.dump(), "t.json", Keys());
  ASSERT_TRUE(scene.ok()) << scene.status().ToString();
  EXPECT_EQ(Profiles::Load(kSource + "/rules/sensor_profiles.json", *scene).status().message(),
            "t: robot.reach_min_m (1.200000 m) must be below robot.reach_max_m (1.000000 m)");
  std::ifstream in(kSource + "/rules/sensor_profiles.json");
  nlohmann::json profiles = nlohmann::json::parse(in);
  const std::string path = ::testing::TempDir() + "/aex-profiles-missing.json";
  profiles["robot"].erase("speed_m_s");
  std::ofstream(path) << profiles.dump();
  EXPECT_EQ(LoadProfileKeys(path).status().message(), path + ": missing setting 'robot.speed_m_s'");
  profiles["robot"]["speed_m_s"] = "0.1";
  std::ofstream(path) << profiles.dump();
  EXPECT_EQ(LoadProfileKeys(path).status().message(),
            path + ": robot.speed_m_s: expected a number, got string \"0.1\"");
}

// Input a typo or a hostile file can give: each is a clear error naming the
// file, never a crash, a hang or a silent choice.
TEST(SceneErrorsTest, HostileFilesAreClearErrors) {
  const std::string scene = kSource + "/scenes/experiment-1.json";
  std::ifstream in(scene);
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // A 100,000-deep array where a number belongs.
  std::string deep = good;
  deep.replace(deep.find("\"seed\""), 0,
               "\"x\": " + std::string(100000, '[') + std::string(100000, ']') + ", ");
  EXPECT_NE(ParseScene(deep, "deep.json", Keys()).status().message().find("deep.json:"),
            std::string::npos);
  EXPECT_NE(
      ParseScene(deep, "deep.json", Keys()).status().message().find("nested deeper than 64 levels"),
      std::string::npos);
  // Unions nested 1,000 deep (each level a recursion of the loader).
  std::string unions = R"({"type": "box", "size": [0.01, 0.01, 0.01]})";
  for (int i = 0; i < 1000; ++i) unions = R"({"type": "union", "parts": [)" + unions + "]}";
  nlohmann::json nested = Base();
  nested["objects"][0]["shape"] = "@";
  std::string nested_text = nested.dump();
  nested_text.replace(nested_text.find("\"@\""), 3, unions);
  EXPECT_NE(ParseScene(nested_text, "unions.json", Keys())
                .status()
                .message()
                .find("nested deeper than 64 levels"),
            std::string::npos);
  // 1e400 anywhere.
  std::string huge = good;
  huge.replace(huge.find("\"seed\""), 0, "\"x\": 1e400, ");
  EXPECT_NE(
      ParseScene(huge, "huge.json", Keys()).status().message().find("a number is out of range"),
      std::string::npos);
  // A key given twice: the last would win silently.
  std::string twice = good;
  twice.replace(twice.find("\"seed\""), 0, "\"seed\": 1, ");
  EXPECT_EQ(ParseScene(twice, "twice.json", Keys()).status().message(),
            "twice.json: key 'seed' is given twice in one object; give each key once");
  // A directory or a FIFO as the scene.
  EXPECT_EQ(LoadSceneFile(kSource + "/scenes", Keys()).status().message(),
            kSource + "/scenes: is a directory; expected a scene file");
  // Sensor profiles whose robot or a sensor is not an object.
  const std::string profiles = ::testing::TempDir() + "/aex-bad-profiles.json";
  std::ofstream(profiles) << R"({"robot": 3, "sensors": {}})";
  EXPECT_EQ(LoadProfileKeys(profiles).status().message(),
            profiles + ": expected a JSON object with the objects 'robot' and 'sensors'");
  std::ofstream(profiles) << R"({"robot": {}, "sensors": {"range": [1, 2]}})";
  EXPECT_EQ(LoadProfileKeys(profiles).status().message(),
            profiles + ": sensors.range: expected an object of profile keys, got array");
}

}  // namespace
}  // namespace aex::drivers::sim
