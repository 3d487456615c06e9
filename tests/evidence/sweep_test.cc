// The noise sweep (#15, item 3): a level scales every noise, calibration error and the arm's
// repeatability, and the errors grow with it.
#include "evidence/sweep.h"

#include <gtest/gtest.h>

#include <fstream>

#include "support/temp_dir.h"

namespace aex::evidence {
namespace {

using nlohmann::json;

json Profiles() {
  std::ifstream in(std::string(AEX_SOURCE_DIR) + "/rules/sensor_profiles.json");
  return json::parse(in);
}

TEST(SweepTest, ALevelScalesTheProfilesDefaultsAndTheScenesOwnSettings) {
  const json profiles = Profiles();
  json scene = {{"format", "aex-scene/1"}, {"sensors", {{"tactile", {{"noise", 3.0}}}}}};
  const json scaled = ScaledNoise(scene, profiles, 2);
  EXPECT_DOUBLE_EQ(scaled["sensors"]["tactile"]["noise"], 6.0);  // the scene's own, doubled
  EXPECT_DOUBLE_EQ(scaled["sensors"]["range"]["noise_m"],
                   2 * profiles["sensors"]["range"]["noise_m"].get<double>());
  EXPECT_DOUBLE_EQ(scaled["sensors"]["vision"]["calibration_deg"],
                   2 * profiles["sensors"]["vision"]["calibration_deg"].get<double>());
  EXPECT_DOUBLE_EQ(scaled["robot"]["repeatability_m"],
                   2 * profiles["robot"]["repeatability_m"].get<double>());
  // What is no noise stays as it is.
  EXPECT_FALSE(scaled["sensors"]["range"].contains("standoff_m"));
  EXPECT_EQ(scaled["format"], "aex-scene/1");
}

TEST(SweepTest, ErrorsGrowWithTheNoise) {
  aex::testing::TempDir dir;
  SweepOptions o;
  o.paths.source_dir = AEX_SOURCE_DIR;
  o.paths.plugin_dir = AEX_PLUGIN_DIR;
  o.work_dir = dir.File("work");
  o.levels = {0.5, 3};
  o.draws = 2;
  o.generated = 1;
  o.experiments = {"experiment-1"};
  Result<Sweep> s = RunSweep(o);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->rows.size(), 4u);  // two levels, two groups
  const SweepRow& quiet = s->rows[0];
  const SweepRow& loud = s->rows[2];
  EXPECT_EQ(quiet.group, "experiments");
  EXPECT_EQ(quiet.objects, 2);
  EXPECT_EQ(quiet.modelled, 2);
  EXPECT_LT(quiet.normal_mean_deg, 0.5);
  EXPECT_GT(loud.normal_mean_deg, quiet.normal_mean_deg);
  EXPECT_GT(loud.vertex_mean_mm, quiet.vertex_mean_mm);
  EXPECT_NE(s->markdown.find("| 3.0× | experiments, "), std::string::npos);
}

}  // namespace
}  // namespace aex::evidence
