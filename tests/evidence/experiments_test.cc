// docs/experiments.md's figures against their aims (#15): every check the document lists is
// met, the document shows each one as it was measured, and its pictures are there to look at.
#include "evidence/experiments.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "support/temp_dir.h"

namespace aex::evidence {
namespace {

Experiments Make(const aex::testing::TempDir& dir) {
  ExperimentsOptions o;
  o.paths.source_dir = AEX_SOURCE_DIR;
  o.paths.plugin_dir = AEX_PLUGIN_DIR;
  o.work_dir = dir.File("work");
  o.picture_dir = dir.File("pictures");
  o.picture_link = "experiments";
  o.stamp = "the test";
  Result<Experiments> e = RunExperiments(o);
  EXPECT_TRUE(e.ok()) << e.status().ToString();
  return e.ok() ? *e : Experiments{};
}

TEST(ExperimentsTest, EveryFigureMeetsItsAimAndTheDocumentShowsIt) {
  aex::testing::TempDir dir;
  const Experiments e = Make(dir);
  std::set<std::string> scenes;
  for (const Check& c : e.checks) {
    EXPECT_TRUE(c.ok()) << c.scene << ": " << c.Text();
    EXPECT_NE(e.markdown.find(c.Text()), std::string::npos) << c.Text();
    scenes.insert(c.scene);
  }
  // Each experiment's objects and the tables: 8 checks a rigid object, 2 a thin or compliant
  // one (13 objects), the orderings, the degradation, the fixed sequence, Tables 4.1 and 4.3.
  EXPECT_GE(e.checks.size(), 80u);
  for (const char* s :
       {"experiment-1", "experiment-2", "experiment-3", "experiment-4", "experiment-5",
        "experiment-6", "experiment-7", "experiment-8", "fixed-sequence", "table-4.1", "table-4.3"})
    EXPECT_TRUE(scenes.count(s)) << s;
  EXPECT_NE(e.markdown.find("of " + std::to_string(e.checks.size()) + " figures meet their aims"),
            std::string::npos);

  // The pictures the document links, each a picture of some size.
  for (const char* name :
       {"experiment-1-camera.png", "experiment-1-threshold.png", "experiment-1-scans.png",
        "experiment-1-steps.png", "experiment-6-steps.png", "experiment-4-imprint-key.png",
        "experiment-4-imprint-wrench.png"}) {
    const cv::Mat image = cv::imread(dir.File("pictures/") + name, cv::IMREAD_UNCHANGED);
    EXPECT_GT(image.cols, 20) << name;
    EXPECT_GT(image.rows, 20) << name;
    EXPECT_NE(e.markdown.find(std::string("(experiments/") + name + ")"), std::string::npos)
        << name;
  }
  // Experiment 1's model grew in steps: the camera's box, the scans' box, then models.
  EXPECT_NE(e.markdown.find("experiment-1-steps.png"), std::string::npos);

  // The committed document is the one the code makes now: every figure it shows is the one
  // measured here (after a change that moves one, scripts/evidence.sh writes it again).
  std::ifstream in(std::string(AEX_SOURCE_DIR) + "/docs/experiments.md");
  std::stringstream committed;
  committed << in.rdbuf();
  for (const Check& c : e.checks) {
    EXPECT_NE(committed.str().find(c.Text()), std::string::npos)
        << "docs/experiments.md does not show " << c.scene << ", " << c.Text()
        << ": run scripts/evidence.sh";
  }
}

TEST(ExperimentsTest, ACheckIsMetOnlyOnTheRightSideOfItsAim) {
  EXPECT_TRUE((Check{"s", "o", "error", 0.9, "<=", 1}.ok()));
  EXPECT_FALSE((Check{"s", "o", "error", 1.1, "<=", 1}.ok()));
  EXPECT_TRUE((Check{"s", "o", "IoU", 0.95, ">=", 0.9}.ok()));
  EXPECT_FALSE((Check{"s", "o", "IoU", 0.85, ">=", 0.9}.ok()));
  EXPECT_FALSE((Check{"s", "o", "surfaces", 7, "==", 8}.ok()));
  EXPECT_EQ((Check{"s", "o", "surfaces", 7, "==", 8}.Text()), "o: surfaces 7 = 8 (NOT MET)");
  EXPECT_EQ((Check{"s", "", "error (deg)", 0.25, "<=", 1}.Text()), "error (deg) 0.25 ≤ 1.00 (met)");
}

}  // namespace
}  // namespace aex::evidence
