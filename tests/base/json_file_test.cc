// The one JSON reader: input a typo or a hostile file can give becomes a clear error that says
// where and what was expected, never a crash or a hang.
#include "base/json_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "support/temp_dir.h"

namespace aex {
namespace {

TEST(JsonFileTest, NestingTooDeepIsRefusedBeforeParsing) {
  const std::string deep =
      "{\"width\": " + std::string(100000, '[') + std::string(100000, ']') + "}";
  Result<nlohmann::json> r = ParseJsonText("scene.json", deep);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(),
            "scene.json:1:74: nested deeper than 64 levels; expected a flatter value");
  // Brackets inside strings do not count.
  EXPECT_TRUE(ParseJsonText("s.json", "{\"about\": \"" + std::string(1000, '[') + "\"}").ok());
}

TEST(JsonFileTest, ANumberOutOfRangeIsAnError) {
  Result<nlohmann::json> r = ParseJsonText("rules/costs.json", "{\"cost\": 1e400}");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message().rfind("rules/costs.json: a number is out of range (", 0), 0u)
      << r.status().message();
  EXPECT_NE(r.status().message().find("expected a finite number"), std::string::npos);
}

TEST(JsonFileTest, AKeyGivenTwiceIsAnError) {
  Result<nlohmann::json> r =
      ParseJsonText("s.json", "{\"a\": {\"speed\": 1, \"speed\": 2}, \"b\": {\"speed\": 3}}");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(),
            "s.json: key 'speed' is given twice in one object; give each key once");
  EXPECT_TRUE(ParseJsonText("s.json", "{\"a\": {\"speed\": 1}, \"b\": {\"speed\": 3}}").ok());
}

TEST(JsonFileTest, MalformedJsonNamesTheLineAndColumn) {
  Result<nlohmann::json> r = ParseJsonText("o.json", "{\n  \"steps\": [1,\n}");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message().rfind("o.json:3:1: malformed JSON (syntax error", 0), 0u)
      << r.status().message();
}

TEST(JsonFileTest, OnlyARegularFileOfAtMostTheLimitIsRead) {
  aex::testing::TempDir dir;
  EXPECT_EQ(ReadJsonFile(dir.File(""), "scene file").status().message(),
            dir.File("") + ": is a directory; expected a scene file");
  const std::string fifo = dir.File("fifo.json");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(ReadJsonFile(fifo, "scene file").status().message(),
            fifo + ": is not a regular file; expected a scene file");
  EXPECT_EQ(ReadJsonFile(dir.File("none.json"), "scene file").status().code(),
            StatusCode::kNotFound);
  const std::string big = dir.File("big.json");
  std::ofstream(big) << "[" << std::string(2000, ' ') << "]";
  JsonLimits small;
  small.max_bytes = 1000;
  EXPECT_EQ(ReadJsonFile(big, "scene file", small).status().message(),
            big + ": 2002 bytes is more than the 1000 bytes a scene file may have");
  EXPECT_TRUE(ReadJsonFile(big, "scene file").ok());
}

TEST(JsonFileTest, KeyPathsAndDidYouMean) {
  const nlohmann::json j = nlohmann::json::parse(R"({"objects": [{"shpe": 1}]})");
  const JsonPath where = JsonPath("scene.json").At("objects").At(0);
  EXPECT_EQ(CheckKeys(where, j["objects"][0], {}, {"shape", "pose"}).message(),
            "scene.json: objects[0]: unknown key 'shpe' (did you mean 'shape'?); expected one of "
            "shape, pose");
  const nlohmann::json speed = nlohmann::json::parse(R"({"speed_m_s": 0, "name": [1]})");
  EXPECT_EQ(
      GetNumber(JsonPath("p.json").At("robot"), speed, "speed_m_s", 1e-3, 2.0).status().message(),
      "p.json: robot.speed_m_s: expected a number in [0.001, 2], got 0");
  EXPECT_EQ(GetString(JsonPath("p.json"), speed, "name").status().message(),
            "p.json: name: expected a string, got array");
}

}  // namespace
}  // namespace aex
