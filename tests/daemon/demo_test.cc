// `aexd demo` end to end: the program writes its hand-made workspace, prints it, and every
// view of the database shows readable rows to the stock sqlite3 tool's queries.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <memory>
#include <string>

#include "../blackboard/temp_dir.h"

namespace {

std::string RunCommand(const std::string& command, int* exit_code) {
  std::string out;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  std::array<char, 4096> buf;
  while (pipe && fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  const int status = pipe ? pclose(pipe) : -1;
  *exit_code = WEXITSTATUS(status);
  return out;
}

const std::string kAexd = std::string(AEX_BINARY_DIR) + "/bin/aexd";

TEST(DemoTest, WritesPrintsAndEveryViewHasRows) {
  aex::testing::TempDir dir;
  const std::string db = dir.File("demo.sqlite");
  int rc = -1;
  const std::string out = RunCommand(kAexd + " demo --db " + db, &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("workspace 1 'workcell'"), std::string::npos) << out;
  EXPECT_NE(out.find("surface.plane = {\"normal\":[0.0,0.0,1.0],\"offset\":0.05}  [verified"),
            std::string::npos) << out;
  EXPECT_NE(out.find("failed (out of range"), std::string::npos) << out;

  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  for (const char* view : {"current_descriptors", "objects_summary", "surfaces_planes",
                           "actions_outcomes", "decisions_log", "events"}) {
    sqlite3_stmt* st = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(h, (std::string("SELECT * FROM ") + view).c_str(), -1, &st,
                                 nullptr), SQLITE_OK) << view;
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
  ASSERT_EQ(sqlite3_prepare_v2(h, "SELECT nz, offset, status FROM surfaces_planes", -1, &st, nullptr),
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
  const std::string planes =
      RunCommand("sqlite3 -readonly " + db + " 'select label, nz, status from surfaces_planes'", &rc);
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

TEST(DemoTest, BadDatabaseFileIsAClearError) {
  aex::testing::TempDir dir;
  const std::string db = dir.File("notes.txt");
  { FILE* f = fopen(db.c_str(), "w"); fputs("not a database", f); fclose(f); }
  int rc = -1;
  const std::string out = RunCommand(kAexd + " show --db " + db, &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("aexd: corrupt: " + db + " is not an SQLite database"), std::string::npos)
      << out;
}

}  // namespace
