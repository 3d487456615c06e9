#include "rules/rulebook.h"

#include <gtest/gtest.h>

#include "support/rules.h"

namespace aex::rules {
namespace {

using testing::Edit;
using testing::RulesFiles;

TEST(RulebookTest, TheProjectRulesLoadAsTables34And35) {
  Result<Rulebook> rules = Rulebook::LoadDirectory(std::string(AEX_SOURCE_DIR) + "/rules");
  ASSERT_TRUE(rules.ok()) << rules.status().ToString();
  EXPECT_EQ(rules->sensors().size(), 4u);
  // Table 3.5, cell by cell where it is non-zero, and 0 elsewhere.
  EXPECT_EQ(rules->cost("workspace.object_count", "vision"), 1);
  EXPECT_EQ(rules->cost("object.bbox", "vision"), 6);
  EXPECT_EQ(rules->cost("object.bbox", "range"), 2);
  EXPECT_EQ(rules->cost("surface.adjacent", "range"), 6);
  EXPECT_EQ(rules->cost("surface.plane", "force"), 4);
  EXPECT_EQ(rules->cost("vertex.location", "tactile"), 5);
  EXPECT_EQ(rules->cost("vertex.location", "vision"), 0);
  EXPECT_EQ(rules->cost("object.compliance", "range"), 0);
  // Table 3.5's eighteen cells, and the five aex adds for the laser (surface count, measured
  // surface points, the jumps in height, the outline, the views of the model's unmeasured
  // faces), two for the wrist
  // (the points it touched, its own calibration), one for the pad (the composite imprint) and one
  // for the camera (a pose in doubt seen again).
  int cells = 0, table_35 = 0;
  for (const auto& x : rules->extractions()) {
    cells += x.cost > 0;
    table_35 += x.cost > 0 && !rules->descriptor(x.descriptor)->reference.empty();
  }
  EXPECT_EQ(table_35,
            4 + 7 + 2 + 5 + 1);  // and the pad's compliance (d6), for a cell without the wrist
  EXPECT_EQ(cells, 4 + 7 + 2 + 5 + 1 + 5 + 1 + 1 + 1 + 1);
  // The three measures stay apart from the cost.
  const Extraction* plr_normal = rules->extraction("surface.plane", "range");
  ASSERT_NE(plr_normal, nullptr);
  EXPECT_GT(plr_normal->reliability, 0.0);
  EXPECT_LE(plr_normal->reliability, 1.0);
  EXPECT_LT(plr_normal->accuracy, rules->extraction("surface.plane", "force")->accuracy);
  // Table 3.4, with d11 depending on d7 and d9 only, as the reference prints it.
  EXPECT_EQ(rules->descriptor("vertex.location")->depends_on,
            (std::vector<std::string>{"surface.plane", "edge.pose"}));
  EXPECT_EQ(rules->descriptor("surface.adjacent")->reference, "d8");
  // Dependencies come first in the dependency order.
  const auto& order = rules->dependency_order();
  auto at = [&](const std::string& n) {
    return std::find(order.begin(), order.end(), n) - order.begin();
  };
  EXPECT_LT(at("object.position"), at("surface.plane"));
  EXPECT_LT(at("edge.pose"), at("edge.length"));
  // And they register with the blackboard.
  blackboard::DescriptorRegistry registry = blackboard::DescriptorRegistry::Builtin();
  ASSERT_TRUE(rules->RegisterDescriptors(&registry).ok());
  EXPECT_NE(registry.Find("object.category"), nullptr);
}

TEST(RulebookTest, MalformedJsonNamesFileLineAndColumn) {
  RulesFiles f;
  f.costs = Edit(f.costs, "\"sensor\": \"vision\",", "\"sensor\": \"vision\",,");
  Result<Rulebook> r = f.Load();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message().rfind("rules/costs.json:5:26: malformed JSON", 0), 0u)
      << r.status().message();
  EXPECT_NE(r.status().message().find("malformed JSON"), std::string::npos);
}

TEST(RulebookTest, UnknownDescriptorInCosts) {
  RulesFiles f;
  f.costs = Edit(f.costs, "\"descriptor\": \"object.bbox\",                  \"cost\": 2",
                 "\"descriptor\": \"object.bbx\",                  \"cost\": 2");
  Result<Rulebook> r = f.Load();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message().rfind(
                "rules/costs.json: sensors[1] (range): extracts[3] (object.bbx): unknown "
                "descriptor 'object.bbx'; did you mean 'object.bbox'? expected one of ",
                0),
            0u)
      << r.status().message();
}

TEST(RulebookTest, UnknownDescriptorInDependencies) {
  RulesFiles f;
  f.descriptors = Edit(f.descriptors, "\"depends_on\": [\"workspace.object_count\"]",
                       "\"depends_on\": [\"workspace.count\"]");
  Result<Rulebook> r = f.Load();
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(
                "rules/descriptors.json: descriptors[1] (workspace.relative_positions): depends "
                "on unknown descriptor 'workspace.count'"),
            std::string::npos)
      << r.status().message();
}

TEST(RulebookTest, UnknownSensor) {
  RulesFiles f;
  f.costs = Edit(f.costs, "\"sensor\": \"force\"", "\"sensor\": \"sonar\"");
  Result<Rulebook> r = f.Load();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(),
            "rules/costs.json: sensors[2] (sonar): unknown sensor 'sonar'; expected one of "
            "vision, range, force, tactile (rules/sensors.json)");
}

TEST(RulebookTest, DependencyCycle) {
  RulesFiles f;
  f.descriptors = Edit(f.descriptors, "\"title\": \"Position of an object\", \"depends_on\": []",
                       "\"title\": \"Position of an object\", \"depends_on\": [\"surface.plane\"]");
  Result<Rulebook> r = f.Load();
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("rules/descriptors.json: dependency cycle: "),
            std::string::npos)
      << r.status().message();
  EXPECT_NE(r.status().message().find("object.position -> surface.plane -> object.position"),
            std::string::npos)
      << r.status().message();
}

TEST(RulebookTest, NegativeAndZeroCost) {
  RulesFiles f;
  f.costs = Edit(f.costs, "\"cost\": 4, \"reliability\": 0.8,  \"accuracy\": 0.12",
                 "\"cost\": -4, \"reliability\": 0.8,  \"accuracy\": 0.12");
  Result<Rulebook> r = f.Load();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(),
            "rules/costs.json: sensors[2] (force): extracts[1] (surface.plane): cost -4.000000 is "
            "negative; expected a positive number (leave the descriptor out where the sensor "
            "cannot extract it)");
  RulesFiles zero;
  zero.costs = Edit(zero.costs, "\"cost\": 2, \"reliability\": 0.9,  \"accuracy\": 200",
                    "\"cost\": 0, \"reliability\": 0.9,  \"accuracy\": 200");
  EXPECT_NE(zero.Load().status().message().find("cost 0 means the sensor cannot extract"),
            std::string::npos);
}

TEST(RulebookTest, MissingKeyWrongTypeUnknownKeyAndBadMeasure) {
  RulesFiles missing;
  missing.costs = Edit(missing.costs, "\"cost\": 1, ", "");
  EXPECT_EQ(missing.Load().status().message(),
            "rules/costs.json: sensors[0] (vision): extracts[0]: missing key 'cost'");
  RulesFiles type;
  type.costs = Edit(type.costs, "\"cost\": 1,", "\"cost\": \"one\",");
  EXPECT_EQ(type.Load().status().message(),
            "rules/costs.json: sensors[0] (vision): extracts[0] (workspace.object_count): 'cost' "
            "must be a number, got string");
  RulesFiles typo;
  typo.sensors = Edit(typo.sensors, "\"contact\": false,\n      \"title\": \"Camera",
                      "\"contcat\": false,\n      \"title\": \"Camera");
  EXPECT_EQ(typo.Load().status().message(),
            "rules/sensors.json: sensors[0]: unknown key 'contcat'; did you mean 'contact'? "
            "expected one of name, reference, title, contact");
  RulesFiles measure;
  measure.costs = Edit(measure.costs, "\"reliability\": 0.95, \"accuracy\": 0.1,",
                       "\"reliability\": 1.5, \"accuracy\": 0.1,");
  EXPECT_NE(measure.Load().status().message().find("reliability must be a probability in (0, 1]"),
            std::string::npos);
  RulesFiles level;
  level.descriptors = Edit(level.descriptors, "\"level\": \"vertex\"", "\"level\": \"corner\"");
  EXPECT_NE(level.Load().status().message().find("unknown level 'corner'"), std::string::npos);
}

TEST(RulebookTest, DuplicatesAndMissingFiles) {
  RulesFiles dup;
  dup.sensors = Edit(dup.sensors, "\"name\": \"range\"", "\"name\": \"vision\"");
  EXPECT_EQ(dup.Load().status().message(),
            "rules/sensors.json: sensors[1] (vision): sensor 'vision' is listed twice");
  Result<Rulebook> none = Rulebook::LoadDirectory("/nonexistent/rules");
  EXPECT_EQ(none.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(none.status().message(),
            "/nonexistent/rules/sensors.json: cannot read the rules file (does the directory "
            "hold the rules?)");
}

}  // namespace
}  // namespace aex::rules
