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

// A database the store made and closed, opened again through a plain SQLite connection, as an
// engineer's tool would.
class StoredDatabase {
 public:
  explicit StoredDatabase(const std::string& name) : path_(dir_.File(name)) {
    EXPECT_TRUE(blackboard::SqliteStore::Open(path_).ok());
    EXPECT_EQ(sqlite3_open(path_.c_str(), &db_), SQLITE_OK);
  }
  ~StoredDatabase() { sqlite3_close(db_); }
  StoredDatabase(const StoredDatabase&) = delete;
  StoredDatabase& operator=(const StoredDatabase&) = delete;

  // The first column of the first row, -1 for none.
  int64_t One(const std::string& sql) {
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr), SQLITE_OK)
        << sql << ": " << sqlite3_errmsg(db_);
    int64_t v = -1;
    if (st && sqlite3_step(st) == SQLITE_ROW) v = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    return v;
  }
  // "ok", or SQLite's message.
  std::string Run(const std::string& sql) {
    char* err = nullptr;
    const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err);
    const std::string message = err ? err : "";
    sqlite3_free(err);
    return rc == SQLITE_OK ? std::string("ok") : message;
  }

 private:
  aex::testing::TempDir dir_;
  std::string path_;
  sqlite3* db_ = nullptr;
};

TEST(MigrationsTest, AnOpenedDatabaseHasTheVersionTableAndEveryView) {
  StoredDatabase stored("v.sqlite");
  const auto one_int = [&](const std::string& sql) { return stored.One(sql); };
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
}

// Schema 3 wrote the CHECK constraints without IN lists (SQLite builds a temporary table for
// one of more than two values each time a statement runs): they still refuse what they
// refused and accept what they accepted.
TEST(MigrationsTest, TheConstraintsRefuseAndAcceptTheSameValuesAsBefore) {
  StoredDatabase stored("checks.sqlite");
  const auto run = [&](const std::string& sql) { return stored.Run(sql); };
  EXPECT_EQ(stored.One("SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND"
                       " name NOT LIKE 'sqlite_%' AND sql LIKE '% IN (%'"),
            1);  // decisions.chooser: two values, compared
  EXPECT_EQ(run("INSERT INTO sessions VALUES (1, 1, 's', 0, '{}')"), "ok");
  const std::string action =
      "INSERT INTO actions (id, seq, session_id, knowledge_source, sensor, state, started_at,"
      " failure) VALUES ";
  EXPECT_EQ(run(action + "(1, 2, 1, 'k', 'range', 'running', 0, 'none')"), "ok");
  EXPECT_EQ(run(action + "(2, 3, 1, 'k', 'range', 'crashed', 0, 'none')").rfind("CHECK", 0), 0u);
  EXPECT_EQ(run(action + "(2, 3, 1, 'k', 'range', 'failed', 0, 'no_reading')"), "ok");
  EXPECT_EQ(run(action + "(3, 4, 1, 'k', 'range', 'failed', 0, 'bogus')").rfind("CHECK", 0), 0u);
  EXPECT_EQ(run("INSERT INTO entities VALUES (1, 5, 'vertex', NULL, 'v', 1)"), "ok");
  EXPECT_EQ(run("INSERT INTO entities VALUES (2, 6, 'corner', NULL, 'c', 1)").rfind("CHECK", 0),
            0u);
  const std::string descriptor =
      "INSERT INTO descriptors (id, seq, entity_id, name, value_type, value_json, status,"
      " knowledge_source, sensor, action_id, time_s, recorded_at) VALUES ";
  EXPECT_EQ(run(descriptor + "(1, 7, 1, 'p', 'point', '[0,0,0]', 'verified', 'k', 'r', 1, 0, 0)"),
            "ok");
  EXPECT_EQ(run(descriptor + "(2, 8, 1, 'p', 'point', '[0,0,0]', 'maybe', 'k', 'r', 1, 0, 0)")
                .rfind("CHECK", 0),
            0u);
  EXPECT_EQ(run("INSERT INTO descriptor_status VALUES (9, 1, 'rejected', 1, '')"), "ok");
  EXPECT_EQ(run("INSERT INTO descriptor_status VALUES (10, 1, 'gone', 1, '')").rfind("CHECK", 0),
            0u);
  EXPECT_EQ(run("PRAGMA integrity_check"), "ok");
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
