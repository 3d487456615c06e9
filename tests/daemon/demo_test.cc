// `aexd demo` end to end: the program writes its hand-made workspace, prints it, and every
// view of the database shows readable rows to the stock sqlite3 tool's queries.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <thread>

#include "support/run_command.h"
#include "support/temp_dir.h"

namespace {

using aex::testing::RunCommand;

const std::string kAexd = std::string(AEX_BINARY_DIR) + "/bin/aexd";

TEST(DemoTest, WritesPrintsAndEveryViewHasRows) {
  aex::testing::TempDir dir;
  const std::string db = dir.File("demo.sqlite");
  int rc = -1;
  const std::string out = RunCommand(kAexd + " demo --db " + db, &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("workspace 1 'workcell'"), std::string::npos) << out;
  EXPECT_NE(out.find("surface.plane = {\"normal\":[0.0,0.0,1.0],\"offset\":0.05}  [verified"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("failed (out of range"), std::string::npos) << out;

  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  for (const char* view : {"current_descriptors", "objects_summary", "surfaces_planes",
                           "actions_outcomes", "decisions_log", "events"}) {
    sqlite3_stmt* st = nullptr;
    ASSERT_EQ(
        sqlite3_prepare_v2(h, (std::string("SELECT * FROM ") + view).c_str(), -1, &st, nullptr),
        SQLITE_OK)
        << view;
    int rows = 0;
    bool has_null_row = false;
    while (sqlite3_step(st) == SQLITE_ROW) {
      ++rows;
      bool all_null = true;
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        all_null &= sqlite3_column_type(st, c) == SQLITE_NULL;
      }
      has_null_row |= all_null;
    }
    sqlite3_finalize(st);
    EXPECT_GT(rows, 0) << view << " is empty";
    EXPECT_FALSE(has_null_row) << view;
  }
  // The surface's current plane is the verified second estimate.
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(
      sqlite3_prepare_v2(h, "SELECT nz, offset, status FROM surfaces_planes", -1, &st, nullptr),
      SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_DOUBLE_EQ(sqlite3_column_double(st, 0), 1.0);
  EXPECT_DOUBLE_EQ(sqlite3_column_double(st, 1), 0.05);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 2)), "verified");
  sqlite3_finalize(st);
  sqlite3_close(h);

  // The stock sqlite3 tool shows readable rows for each view, as an engineer would see them.
  for (const char* view : {"current_descriptors", "objects_summary", "surfaces_planes",
                           "actions_outcomes", "decisions_log", "events"}) {
    const std::string rows =
        RunCommand("sqlite3 -readonly " + db + " 'select * from " + view + "'", &rc);
    EXPECT_EQ(rc, 0) << view << ": " << rows;
    EXPECT_GT(std::count(rows.begin(), rows.end(), '\n'), 0) << view;
  }
  const std::string planes = RunCommand(
      "sqlite3 -readonly " + db + " 'select label, nz, status from surfaces_planes'", &rc);
  EXPECT_EQ(planes, "top|1.0|verified\n");

  // Run twice on the same file: refused unless --replace.
  const std::string again = RunCommand(kAexd + " demo --db " + db, &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(again.find("already holds a blackboard; pass --replace"), std::string::npos) << again;
  RunCommand(kAexd + " demo --replace --db " + db, &rc);
  EXPECT_EQ(rc, 0);
  // `aexd show` reads it back.
  const std::string shown = RunCommand(kAexd + " show --db " + db, &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_NE(shown.find("5 actions"), std::string::npos) << shown;
}

// Width and height from a PNG file's IHDR chunk; {0, 0} when it is not a PNG.
std::pair<int, int> PngSize(const std::string& path) {
  FILE* f = fopen(path.c_str(), "rb");
  if (!f) return {0, 0};
  unsigned char head[24] = {};
  const size_t n = fread(head, 1, sizeof head, f);
  fclose(f);
  if (n < 24 || head[0] != 0x89 || head[1] != 'P' || head[2] != 'N' || head[3] != 'G')
    return {0, 0};
  auto be32 = [&](int at) {
    return (head[at] << 24) | (head[at + 1] << 16) | (head[at + 2] << 8) | head[at + 3];
  };
  return {be32(16), be32(20)};
}

TEST(SimRenderTest, WritesWhatEachSensorSeesOfScene6) {
  aex::testing::TempDir dir;
  const std::string out = dir.File("render");
  int rc = -1;
  const std::string text = RunCommand(kAexd + " sim render --scene " + std::string(AEX_SOURCE_DIR) +
                                          "/scenes/experiment-6.json --out " + out + " --grid 60",
                                      &rc);
  ASSERT_EQ(rc, 0) << text;
  EXPECT_NE(text.find("scene experiment-6: 4 objects"), std::string::npos) << text;
  EXPECT_EQ(PngSize(out + "/camera.png"), std::make_pair(512, 480));
  EXPECT_EQ(PngSize(out + "/range.png"), std::make_pair(60, 60));
  EXPECT_EQ(PngSize(out + "/tactile.png"), std::make_pair(16 * 16, 10 * 16));
  // A scene file with a mistake: the error names it.
  const std::string bad = dir.File("bad.json");
  {
    FILE* f = fopen(bad.c_str(), "w");
    fputs("{\"format\": \"aex-scene/1\"}", f);
    fclose(f);
  }
  const std::string err = RunCommand(kAexd + " sim render --scene " + bad + " --out " + out, &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(err.find(bad + ": missing required key 'name'"), std::string::npos) << err;
}

TEST(PluginsCommandTest, ListsWhatIsLoadedAndWhatIsRefused) {
  int rc = -1;
  const std::string out = RunCommand(kAexd + " plugins", &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_NE(
      out.find("vision.localize_objects (vision): needs nothing; produces workspace.object_count"),
      std::string::npos)
      << out;
  EXPECT_NE(
      out.find("range.centroid_height (range): needs object.position; produces object.position"),
      std::string::npos)
      << out;
  EXPECT_NE(out.find("4 plugins, 19 knowledge sources loaded"), std::string::npos) << out;
  const std::string bad = RunCommand(
      kAexd + " plugins --plugins " + std::string(AEX_BINARY_DIR) + "/test_plugins", &rc);
  EXPECT_EQ(rc, 0);  // a refused plugin is reported; the rest go on
  EXPECT_NE(bad.find("libold_version.so: refused: built for plugin API version 0"),
            std::string::npos)
      << bad;
}

TEST(DemoTest, BadDatabaseFileIsAClearError) {
  aex::testing::TempDir dir;
  const std::string db = dir.File("notes.txt");
  {
    FILE* f = fopen(db.c_str(), "w");
    fputs("not a database", f);
    fclose(f);
  }
  int rc = -1;
  const std::string out = RunCommand(kAexd + " show --db " + db, &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("aexd: corrupt: " + db + " is not an SQLite database"), std::string::npos)
      << out;
}

}  // namespace

namespace {

// `aexd rules` checks every rules file, with --rules before or after the subcommand.
TEST(RulesCommandTest, ChecksEveryRulesFileWithTheOptionAnywhere) {
  aex::testing::TempDir dir;
  const std::string rules = dir.File("rules");
  std::filesystem::copy(std::string(AEX_SOURCE_DIR) + "/rules", rules);
  int rc = -1;
  const std::string good = RunCommand(kAexd + " rules --rules " + rules, &rc);
  EXPECT_EQ(rc, 0) << good;
  EXPECT_NE(good.find("surface.plane"), std::string::npos) << good;
  // A mistake in the scheduling rules or the sensor profiles is found too.
  { std::ofstream(rules + "/scheduling.json") << R"({"format": "aex-scheduling/1", "rules": [)"; }
  const std::string bad_policy = RunCommand(kAexd + " --rules " + rules + " rules", &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(bad_policy.find(rules + "/scheduling.json:1:"), std::string::npos) << bad_policy;
  std::filesystem::copy_file(std::string(AEX_SOURCE_DIR) + "/rules/scheduling.json",
                             rules + "/scheduling.json",
                             std::filesystem::copy_options::overwrite_existing);
  { std::ofstream(rules + "/sensor_profiles.json") << R"({"robot": {}, "sensors": {}})"; }
  const std::string bad_profiles = RunCommand(kAexd + " rules --rules " + rules, &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(bad_profiles.find(rules + "/sensor_profiles.json: missing setting"), std::string::npos)
      << bad_profiles;
}

// The report is rebuilt from the database of an exploration: the same as the one written then.
TEST(ReportCommandTest, RebuildsTheReportFromTheDatabase) {
  aex::testing::TempDir dir;
  const std::string scene = std::string(AEX_SOURCE_DIR) + "/scenes/experiment-1.json";
  int rc = -1;
  RunCommand(kAexd + " explore --scene " + scene + " --db " + dir.File("bb.sqlite") + " --report " +
                 dir.File("explored.json"),
             &rc);
  ASSERT_EQ(rc, 0);
  RunCommand(kAexd + " report --db " + dir.File("bb.sqlite") + " --scene " + scene + " --report " +
                 dir.File("rebuilt.json"),
             &rc);
  ASSERT_EQ(rc, 0);
  std::ifstream a(dir.File("explored.json")), b(dir.File("rebuilt.json"));
  const std::string explored((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
  const std::string rebuilt((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
  EXPECT_FALSE(explored.empty());
  EXPECT_EQ(rebuilt, explored);
  // Without the scene there is no truth to compare with.
  const std::string bare = RunCommand(kAexd + " report --db " + dir.File("bb.sqlite"), &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(bare.find("\"truth\""), std::string::npos);
  EXPECT_NE(bare.find("\"stop_reason\": \"nothing applicable is left\""), std::string::npos);
}

}  // namespace

namespace {

// SIGTERM stops `aexd explore` whenever it comes: before the exploration began (still loading)
// the process ends at once; after, the running action is aborted and the report is written.
TEST(ExploreCommandTest, SigtermStopsItWhetherLoadingOrExploring) {
  aex::testing::TempDir dir;
  // Thirty-two blocks: an exploration that lasts long enough (a second here) to be stopped in
  // the middle.
  const std::string scene = dir.File("blocks.json");
  {
    std::ofstream out(scene);
    out << R"({"format": "aex-scene/1", "name": "blocks", "workspace": {"min": [0, 0, 0], "max": [0.3, 0.3, 0.2]},
               "objects": [)";
    for (int i = 0; i < 32; ++i) {
      out << (i ? "," : "") << R"({"id": "b)" << i
          << R"(", "shape": {"type": "box", "size": [0.02, 0.02, 0.02]},
              "pose": {"position": [)"
          << 0.025 + 0.036 * (i % 8) << ", " << 0.05 + 0.065 * (i / 8)
          << R"(, 0], "rpy_deg": [0, 0, 0]}})";
    }
    out << "]}";
  }
  for (int delay_ms : {0, 250}) {
    const std::string report = dir.File("report-" + std::to_string(delay_ms) + ".json");
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, STDERR_FILENO);
      ::execl(kAexd.c_str(), kAexd.c_str(), "explore", "--scene", scene.c_str(), "--report",
              report.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    ::kill(pid, SIGTERM);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    // Before its handlers are in place the signal's default action ends it; then it exits
    // with 128 + SIGTERM while loading.
    const bool before = (WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) ||
                        (WIFEXITED(status) && WEXITSTATUS(status) == 128 + SIGTERM);
    if (before) {
      EXPECT_FALSE(std::filesystem::exists(report));  // stopped before anything was explored
    } else {
      ASSERT_TRUE(WIFEXITED(status));
      EXPECT_EQ(WEXITSTATUS(status), 0);
      std::ifstream in(report);
      const std::string text((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
      EXPECT_NE(text.find("aborted by the operator: signal"), std::string::npos)
          << text.substr(0, 200);
    }
  }
}

}  // namespace
