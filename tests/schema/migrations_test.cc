#include "schema/migrations.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <string>

#include "blackboard/blackboard.h"
#include "support/temp_dir.h"

namespace aex::schema {
namespace {

TEST(MigrationsTest, NumberedFromOneWithoutGaps) {
  auto all = Migrations();
  ASSERT_FALSE(all.empty());
  for (size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].version, static_cast<int>(i + 1));
    EXPECT_FALSE(all[i].sql.empty());
  }
  EXPECT_EQ(LatestVersion(), all.back().version);
}

// Each view a person would query, with a column it must have.
struct ViewCase {
  const char* view;
  const char* column;
};

TEST(MigrationsTest, AnOpenedDatabaseHasTheVersionTableAndEveryView) {
  aex::testing::TempDir dir;
  const std::string path = dir.File("v.sqlite");
  { ASSERT_TRUE(blackboard::SqliteStore::Open(path).ok()); }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  auto one_int = [&](const std::string& sql) {
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK)
        << sql << ": " << sqlite3_errmsg(db);
    int64_t v = -1;
    if (st && sqlite3_step(st) == SQLITE_ROW) v = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    return v;
  };
  EXPECT_EQ(one_int("SELECT MAX(version) FROM aex_schema_version"), LatestVersion());
  EXPECT_EQ(one_int("PRAGMA user_version"), LatestVersion());
  EXPECT_EQ(one_int("PRAGMA application_id"), blackboard::SqliteStore::kApplicationId);
  const ViewCase views[] = {
      {"current_descriptors", "value"}, {"objects_summary", "bbox_max"},  {"surfaces_planes", "nz"},
      {"actions_outcomes", "reason"},   {"decisions_log", "explanation"}, {"events", "kind"},
  };
  for (const ViewCase& v : views) {
    EXPECT_EQ(one_int(std::string("SELECT count(") + v.column + ") FROM " + v.view), 0) << v.view;
  }
  sqlite3_close(db);
}

TEST(MigrationsTest, ApplyingIsIdempotent) {
  aex::testing::TempDir dir;
  const std::string path = dir.File("twice.sqlite");
  { ASSERT_TRUE(blackboard::SqliteStore::Open(path).ok()); }
  auto again = blackboard::SqliteStore::Open(path);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ((*again)->schema_version(), LatestVersion());
}

}  // namespace
}  // namespace aex::schema
