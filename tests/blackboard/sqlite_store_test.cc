#include "blackboard/sqlite_store.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "blackboard/blackboard.h"
#include "blackboard/pending.h"
#include "fixtures.h"
#include "schema/migrations.h"
#include "support/temp_dir.h"

namespace aex::blackboard {
namespace {

using geometry::Vec3;
using testing::Cell;
using testing::MakeCell;
using testing::PlaneZ;
using testing::RunAction;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs SQL on the file through a plain SQLite connection, as another program would.
void RawExec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err), SQLITE_OK) << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(db);
}

int64_t RawCount(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr);
  int64_t n = -1;
  if (sqlite3_step(st) == SQLITE_ROW) n = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  sqlite3_close(db);
  return n;
}

class SqliteStoreTest : public ::testing::Test {
 protected:
  aex::testing::TempDir dir_;
  std::string path_ = dir_.File("bb.sqlite");
};

TEST_F(SqliteStoreTest, EverythingComesBackAfterReopening) {
  Cell cell;
  DescriptorId second_plane = 0;
  Seq last_seq = 0;
  {
    auto bb = *Blackboard::OpenFile(path_);
    cell = MakeCell(*bb);
    ActionBatch b;
    PostOptions options = PostOptions::Superseding(cell.plane);
    options.status = DescriptorStatus::kVerified;
    options.uncertainty = {0.9, std::vector<double>(16, 1e-6)};
    options.time_s = 12.5;
    b.PostDescriptor(cell.surface, "surface.plane", *geometry::Plane::Create({0, 0.1, 1}, 0.05),
                     options);
    Observation o;
    o.info.kind = "range_scan";
    o.info.encoding = "f64le";
    o.info.sensor_pose = geometry::Pose::FromRpy(Vec3(0.1, 0.2, 0.3), 0.1, 0.2, 0.3);
    o.info.meta_json = R"({"points": 3})";
    o.data = {0, 255, 7};
    b.AddObservation(std::move(o));
    second_plane =
        RunAction(*bb, cell.session, "range.surface_normal", "range", cell.surface, std::move(b))
            .descriptors[0];
    Decision d;
    d.session = cell.session;
    d.chooser = "operator";
    d.knowledge_source = "range.surface_normal";
    d.target = cell.surface;
    d.action = 2;
    ASSERT_TRUE(bb->RecordDecision(d).ok());
    last_seq = bb->snapshot()->last_seq();
  }
  auto bb = Blackboard::OpenFile(path_);
  ASSERT_TRUE(bb.ok()) << bb.status().ToString();
  Snapshot s = (*bb)->snapshot();
  EXPECT_EQ(s->last_seq(), last_seq);
  EXPECT_EQ(s->entity_count(), 3u);
  EXPECT_EQ(s->event_count(), static_cast<size_t>(last_seq));
  EXPECT_EQ(s->entity(cell.surface)->label, "top");
  EXPECT_EQ(s->entity(cell.surface)->parent, cell.object);
  EXPECT_EQ(s->descriptor(cell.plane)->status, DescriptorStatus::kSuperseded);
  const Descriptor* d = s->Current(cell.surface, "surface.plane");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->id, second_plane);
  EXPECT_EQ(d->status, DescriptorStatus::kVerified);
  EXPECT_TRUE(std::get<geometry::Plane>(d->value).normal().isApprox(Vec3(0, 0.1, 1).normalized()));
  EXPECT_EQ(*d->uncertainty.confidence, 0.9);
  EXPECT_EQ(d->uncertainty.covariance.size(), 16u);
  EXPECT_EQ(d->time_s, 12.5);
  EXPECT_EQ(d->provenance.knowledge_source, "range.surface_normal");
  std::vector<ObservationId> obs = s->ObservationsOf(d->provenance.action);
  ASSERT_EQ(obs.size(), 1u);
  Result<Observation> o = (*bb)->ReadObservation(obs[0]);
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->data, (std::vector<uint8_t>{0, 255, 7}));
  EXPECT_TRUE(o->info.sensor_pose->IsApprox(
      geometry::Pose::FromRpy(Vec3(0.1, 0.2, 0.3), 0.1, 0.2, 0.3), 1e-12));
  EXPECT_EQ(s->decision(1)->chooser, "operator");
  EXPECT_EQ(s->action(2)->state, ActionState::kSucceeded);
}

TEST_F(SqliteStoreTest, AReopenedBlackboardGoesOnWhereItStopped) {
  Cell cell;
  {
    auto bb = *Blackboard::OpenFile(path_);
    cell = MakeCell(*bb);
  }
  auto bb = *Blackboard::OpenFile(path_);
  ActionBatch b;
  EntityRef obj = b.NewEntity(EntityKind::kObject, cell.workspace, "o2");
  b.PostDescriptor(obj, "object.position", Vec3(0.2, 0.2, 0));
  CommitReceipt r = RunAction(*bb, cell.session, "vision.localize_objects", "vision",
                              cell.workspace, std::move(b));
  EXPECT_EQ(r.entities[0], 4);
  EXPECT_EQ(r.descriptors[0], 3);
  EXPECT_EQ(bb->snapshot()->Children(cell.workspace).size(), 2u);
}

TEST_F(SqliteStoreTest, AFailedActionKeepsItsFailureKindAcrossReopening) {
  ActionId failed = 0;
  {
    auto bb = *Blackboard::OpenFile(path_);
    Cell cell = MakeCell(*bb);
    failed = *bb->BeginAction({cell.session, "range.side_surfaces", "range", cell.object});
    ActionBatch b;
    b.Fail(FailureKind::kUnreachable,
           "unreachable: the tool would tilt 70 deg, past its 60 deg limit");
    ASSERT_TRUE(bb->Commit(failed, std::move(b)).ok());
  }
  auto bb = *Blackboard::OpenFile(path_);
  const Action* a = bb->snapshot()->action(failed);
  EXPECT_EQ(a->state, ActionState::kFailed);
  EXPECT_EQ(a->failure, FailureKind::kUnreachable);
  EXPECT_EQ(RawCount(path_, "SELECT count(*) FROM actions WHERE failure = 'unreachable'"), 1);
  EXPECT_EQ(RawCount(path_, "SELECT count(*) FROM actions WHERE failure = 'none'"),
            static_cast<int64_t>(bb->snapshot()->action_count()) - 1);
}

// Given a database of schema version 1 (no failure column) with failed actions, opening it
// reads each failure's kind off the words it was recorded with.
TEST_F(SqliteStoreTest, AVersionOneDatabaseGetsTheFailureKindsOfItsActions) {
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    const std::string v1(schema::Migrations()[0].sql);
    ASSERT_EQ(sqlite3_exec(db, v1.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
    const std::string rows =
        "CREATE TABLE aex_schema_version (version INTEGER PRIMARY KEY, name TEXT NOT NULL, "
        "applied_at REAL NOT NULL);"
        "INSERT INTO aex_schema_version VALUES (1, 'initial', 0);"
        "PRAGMA application_id = " +
        std::to_string(SqliteStore::kApplicationId) +
        "; PRAGMA user_version = 1;"
        "INSERT INTO sessions VALUES (1, 1, 's', 0, '{}');"
        "INSERT INTO actions (id, seq, session_id, knowledge_source, sensor, state, reason, "
        "started_at, finished_at,"
        " finished_seq) VALUES"
        " (1, 2, 1, 'range.surface_normal', 'range', 'failed', 'sensor failed: timed out', 0, 1, "
        "3),"
        " (2, 4, 1, 'range.side_surfaces', 'range', 'failed', 'unreachable: too far', 0, 1, 5),"
        " (3, 6, 1, 'range.surface_type', 'range', 'failed', 'no return: every reading was "
        "missing', 0, 1, 7),"
        " (4, 8, 1, 'tactile.trace_edges', 'tactile', 'failed', 'found 2 edges of the face', 0, 1, "
        "9),"
        " (5, 10, 1, 'force.compliance', 'force', 'succeeded', '', 0, 1, 11);";
    char* err = nullptr;
    ASSERT_EQ(sqlite3_exec(db, rows.c_str(), nullptr, nullptr, &err), SQLITE_OK)
        << (err ? err : "");
    sqlite3_close(db);
  }
  Result<std::unique_ptr<Blackboard>> bb = Blackboard::OpenFile(path_);
  ASSERT_TRUE(bb.ok()) << bb.status().ToString();
  const Snapshot s = (*bb)->snapshot();
  EXPECT_EQ(s->action(1)->failure, FailureKind::kSensorFault);
  EXPECT_EQ(s->action(2)->failure, FailureKind::kUnreachable);
  EXPECT_EQ(s->action(3)->failure, FailureKind::kNoReading);
  EXPECT_EQ(s->action(4)->failure, FailureKind::kNoResult);
  EXPECT_EQ(s->action(5)->failure, FailureKind::kNone);
}

TEST_F(SqliteStoreTest, AnActionRunningWhenTheProcessStoppedIsMarkedInterrupted) {
  ActionId running = 0;
  {
    auto bb = *Blackboard::OpenFile(path_);
    Cell cell = MakeCell(*bb);
    running = *bb->BeginAction({cell.session, "tactile.trace_contour", "tactile", cell.surface});
    // The blackboard goes away without the action committing.
  }
  auto bb = *Blackboard::OpenFile(path_);
  EXPECT_EQ(bb->interrupted_at_open(), std::vector<ActionId>{running});
  const Action* a = bb->snapshot()->action(running);
  EXPECT_EQ(a->state, ActionState::kInterrupted);
  EXPECT_EQ(a->reason,
            "the process ended while this action was running; nothing it found was kept");
  EXPECT_EQ(a->failure, FailureKind::kInterrupted);
  EXPECT_EQ(bb->snapshot()->EventsSince(0).back().kind, EventKind::kActionFinished);
  EXPECT_EQ(RawCount(path_, "SELECT count(*) FROM actions WHERE state = 'interrupted'"), 1);
  // Opening again finds nothing more to interrupt.
  bb.reset();
  EXPECT_TRUE((*Blackboard::OpenFile(path_))->interrupted_at_open().empty());
}

TEST_F(SqliteStoreTest, RefusesAFileThatIsNotADatabaseAndLeavesItUntouched) {
  { std::ofstream(path_) << "this is a shopping list, not a database\n"; }
  const std::string before = ReadFile(path_);
  Result<std::unique_ptr<SqliteStore>> s = SqliteStore::Open(path_);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kCorrupt);
  EXPECT_EQ(s.status().message(),
            path_ +
                " is not an SQLite database (its header is not 'SQLite format 3'); expected "
                "an aex blackboard. The file was left untouched.");
  EXPECT_EQ(ReadFile(path_), before);
}

TEST_F(SqliteStoreTest, RefusesAnotherApplicationsDatabase) {
  RawExec(path_,
          "CREATE TABLE customers (id INTEGER PRIMARY KEY, name TEXT);"
          "INSERT INTO customers VALUES (1, 'Ada');");
  const std::string before = ReadFile(path_);
  Result<std::unique_ptr<SqliteStore>> s = SqliteStore::Open(path_);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().message(),
            path_ +
                " is an SQLite database of another application (it has 1 tables but no aex "
                "schema); expected an aex blackboard. The file was left untouched.");
  EXPECT_EQ(ReadFile(path_), before);
}

TEST_F(SqliteStoreTest, RefusesADatabaseOfANewerSchema) {
  {
    auto bb = *Blackboard::OpenFile(path_);
    MakeCell(*bb);
  }
  RawExec(path_, "INSERT INTO aex_schema_version VALUES (99, 'from the future', 0)");
  Result<std::unique_ptr<SqliteStore>> s = SqliteStore::Open(path_);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kIncompatible);
  EXPECT_NE(s.status().message().find("has schema version 99, newer than version " +
                                      std::to_string(schema::LatestVersion()) +
                                      " that this aex supports; open it with a newer aex"),
            std::string::npos)
      << s.status().message();
  // Nothing was lost: the rows are all still there.
  EXPECT_EQ(RawCount(path_, "SELECT count(*) FROM descriptors"), 2);
}

TEST_F(SqliteStoreTest, RefusesADamagedDatabase) {
  {
    auto bb = *Blackboard::OpenFile(path_);
    Cell cell = MakeCell(*bb);
    for (int i = 0; i < 40; ++i) {
      ActionBatch b;
      for (int k = 0; k < 50; ++k) {
        b.PostDescriptor(cell.object, "object.position", Vec3(0.001 * k, 0.002 * i, 0));
      }
      RunAction(*bb, cell.session, "vision.localize_objects", "vision", cell.workspace,
                std::move(b));
    }
  }
  // Scribble over pages in the middle of the file (the WAL was checkpointed at close).
  std::string bytes = ReadFile(path_);
  ASSERT_GT(bytes.size(), 40000u);
  for (size_t i = 12 * 4096; i < 20 * 4096 && i < bytes.size(); ++i)
    bytes[i] = static_cast<char>(i * 31);
  { std::ofstream(path_, std::ios::binary | std::ios::trunc) << bytes; }
  Result<std::unique_ptr<Blackboard>> bb = Blackboard::OpenFile(path_);
  ASSERT_FALSE(bb.ok());
  EXPECT_EQ(bb.status().code(), StatusCode::kCorrupt) << bb.status().ToString();
  EXPECT_EQ(bb.status().message().rfind(path_, 0), 0u) << bb.status().message();
}

// Another process, the stock sqlite3 shell, holds the database's write lock until told to
// let go. (A forked copy of this process would share SQLite's in-process lock bookkeeping,
// so the lock is taken by a fresh program.)
class LockingProcess {
 public:
  explicit LockingProcess(const std::string& path) : ready_(path + ".locked") {
    std::filesystem::remove(ready_);
    int in[2];
    EXPECT_EQ(pipe(in), 0);
    pid_ = fork();
    if (pid_ == 0) {
      dup2(in[0], 0);
      close(in[0]);
      close(in[1]);
      execlp("sqlite3", "sqlite3", path.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    close(in[0]);
    input_ = in[1];
    Say("BEGIN EXCLUSIVE;\n.system touch " + ready_ + "\n");
    for (int i = 0; i < 1000 && !std::filesystem::exists(ready_); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_TRUE(std::filesystem::exists(ready_)) << "sqlite3 did not take the lock";
  }
  ~LockingProcess() { Release(); }
  void Release() {
    if (pid_ <= 0) return;
    Say("ROLLBACK;\n.quit\n");
    close(input_);
    int status = 0;
    waitpid(pid_, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
    pid_ = -1;
  }

 private:
  void Say(const std::string& text) {
    EXPECT_EQ(write(input_, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  }
  std::string ready_;
  pid_t pid_ = -1;
  int input_ = -1;
};

TEST_F(SqliteStoreTest, ALockHeldByAnotherProcessIsAClearErrorAndLosesNothing) {
  SqliteOptions quick;
  quick.busy_timeout_ms = 50;
  auto bb = *Blackboard::OpenFile(path_, {}, quick);
  Cell cell = MakeCell(*bb);
  ActionId a = *bb->BeginAction({cell.session, "range.surface_normal", "range", cell.surface});

  // Given another process that holds the write lock,
  LockingProcess other(path_);
  ActionBatch b;
  b.PostDescriptor(cell.surface, "surface.plane", PlaneZ(0.052),
                   PostOptions::Superseding(cell.plane));
  ActionBatch copy = b;
  // when the action commits, it fails with a message that says what to do,
  Result<CommitReceipt> r = bb->Commit(a, std::move(b));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(r.status().message().find("the database is locked by another process; close the "
                                      "program that holds it, or try again"),
            std::string::npos)
      << r.status().message();
  EXPECT_EQ(bb->snapshot()->Current(cell.surface, "surface.plane")->id, cell.plane);
  // and once the other process lets go, the same action commits and nothing was lost.
  other.Release();
  ASSERT_TRUE(bb->Commit(a, std::move(copy)).ok());
  EXPECT_EQ(RawCount(path_, "SELECT count(*) FROM descriptors"), 3);
  bb.reset();
  // Opening while another process holds the lock is refused the same way.
  LockingProcess again(path_);
  Result<std::unique_ptr<Blackboard>> reopened = Blackboard::OpenFile(path_, {}, quick);
  ASSERT_FALSE(reopened.ok());
  EXPECT_EQ(reopened.status().code(), StatusCode::kUnavailable) << reopened.status().ToString();
}

TEST_F(SqliteStoreTest, OneWriterProcessAtATime) {
  auto first = *Blackboard::OpenFile(path_);
  Result<std::unique_ptr<Blackboard>> second = Blackboard::OpenFile(path_);
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().message(),
            path_ + " is open for writing in another aex process (" + path_ +
                "-aexlock is locked); stop that process or use another database");
  first.reset();
  EXPECT_TRUE(Blackboard::OpenFile(path_).ok());
}

TEST_F(SqliteStoreTest, AFullDiskFailsTheActionAndKeepsWhatWasCommitted) {
  Cell cell;
  int committed = 0;
  {
    // A database that may not grow past 256 KiB, as on a nearly full disk.
    SqliteOptions small;
    small.max_size_bytes = 256 * 1024;
    auto bb = *Blackboard::OpenFile(path_, {}, small);
    cell = MakeCell(*bb);
    Status last;
    for (int i = 0; i < 100 && last.ok(); ++i) {
      Result<ActionId> a =
          bb->BeginAction({cell.session, "vision.localize_objects", "vision", cell.workspace});
      if (!a.ok()) {
        last = a.status();
        break;
      }
      ActionBatch b;
      b.PostDescriptor(cell.workspace, "workspace.object_count", int64_t{i});
      Observation image;
      image.info.kind = "image";
      image.info.encoding = "raw";
      image.data.assign(20000, static_cast<uint8_t>(i));
      b.AddObservation(std::move(image));
      Snapshot before = bb->snapshot();
      Result<CommitReceipt> r = bb->Commit(*a, std::move(b));
      last = r.status();
      if (r.ok()) {
        ++committed;
      } else {
        EXPECT_EQ(bb->snapshot()->last_seq(), before->last_seq());
      }
    }
    ASSERT_EQ(last.code(), StatusCode::kResourceExhausted) << last.ToString();
    EXPECT_NE(last.message().find("database or disk is full"), std::string::npos);
    EXPECT_GT(committed, 3);
  }
  // Everything committed before the disk filled is there and whole.
  auto bb = *Blackboard::OpenFile(path_);
  Snapshot s = bb->snapshot();
  int succeeded = 0;
  for (size_t id = 1; id <= s->action_count(); ++id) {
    const Action* a = s->action(static_cast<ActionId>(id));
    if (a->knowledge_source != "vision.localize_objects") continue;
    if (a->state == ActionState::kSucceeded) {
      ++succeeded;
      ASSERT_EQ(s->ObservationsOf(a->id).size(), 1u);
      EXPECT_EQ(bb->ReadObservation(s->ObservationsOf(a->id)[0])->data.size(), 20000u);
    }
  }
  EXPECT_EQ(succeeded, committed);
}

// Given one database reached by two paths (a symlink), the second open is refused as a second
// writer; and a location that cannot hold a database says so, naming the directory.
TEST_F(SqliteStoreTest, ASymlinkedPathIsTheSameDatabaseAndABadLocationIsNamed) {
  Result<std::unique_ptr<SqliteStore>> first = SqliteStore::Open(path_);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  const std::string link = dir_.File("link.sqlite");
  std::filesystem::create_symlink(path_, link);
  Result<std::unique_ptr<SqliteStore>> second = SqliteStore::Open(link);
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(second.status().message().find("is open for writing in another aex process"),
            std::string::npos)
      << second.status().message();
  const std::string nowhere = dir_.File("no-such-dir/bb.sqlite");
  EXPECT_EQ(SqliteStore::Open(nowhere).status().message(),
            nowhere + ": the directory " + dir_.File("no-such-dir") +
                " does not exist; create it or give another path");
}

// The WAL files stay when the database closes, so an operator can open it read-only (a reader
// that cannot create them could not open a WAL database otherwise).
TEST_F(SqliteStoreTest, TheWalFilesStaySoAReadOnlyOpenWorks) {
  {
    auto bb = *Blackboard::OpenFile(path_);
    MakeCell(*bb);
  }
  EXPECT_TRUE(std::filesystem::exists(path_ + "-wal"));
  EXPECT_TRUE(std::filesystem::exists(path_ + "-shm"));
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(path_.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT count(*) FROM entities", -1, &st, nullptr), SQLITE_OK)
      << sqlite3_errmsg(db);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_GT(sqlite3_column_int64(st, 0), 0);
  sqlite3_finalize(st);
  sqlite3_close(db);
}

// Once the blackboard closes, its log is empty: the database file alone holds the data (while
// open, the log keeps its space to be written over).
TEST_F(SqliteStoreTest, ClosingLeavesTheLogEmptyAndEverythingInTheDatabaseFile) {
  {
    auto bb = *Blackboard::OpenFile(path_);
    Cell cell = MakeCell(*bb);
    for (int i = 0; i < 50; ++i) {
      ActionBatch b;
      b.PostDescriptor(cell.object, "object.position", Vec3(0.001 * i, 0, 0));
      RunAction(*bb, cell.session, "range.scan", "range", cell.object, std::move(b));
    }
    EXPECT_GT(std::filesystem::file_size(path_ + "-wal"), 0u);
  }
  EXPECT_EQ(std::filesystem::file_size(path_ + "-wal"), 0u);
  EXPECT_EQ(RawCount(path_, "SELECT count(*) FROM descriptors"), 52);
}

// What one small action writes to the log: nothing at its start nor for the decision that chose
// it (both wait in memory and in the lock file), then one transaction: the pages of its
// descriptor (the table's and its three indexes'), the action's page and the decisions' two (the
// table's and its seq index's). Before, the start and the decision were each a transaction of
// their own.
TEST_F(SqliteStoreTest, AnActionIsOneTransactionWithItsStartAndItsDecision) {
  auto bb = *Blackboard::OpenFile(path_);
  Cell cell = MakeCell(*bb);
  const std::string wal = path_ + "-wal";
  const int64_t frame = RawCount(path_, "PRAGMA page_size") + 24;  // a frame's header: 24 bytes
  const auto log_size = [&] { return static_cast<int64_t>(std::filesystem::file_size(wal)); };
  const int64_t before = log_size();
  Result<ActionId> a = bb->BeginAction({cell.session, "range.scan", "range", cell.object});
  ASSERT_TRUE(a.ok());
  Decision d;
  d.session = cell.session;
  d.chooser = "rules";
  d.knowledge_source = "range.scan";
  d.target = cell.object;
  d.action = *a;
  ASSERT_TRUE(bb->RecordDecision(d).ok());
  EXPECT_EQ(log_size(), before);
  ActionBatch b;
  b.PostDescriptor(cell.object, "object.position", Vec3(0.2, 0.1, 0.05));
  ASSERT_TRUE(bb->Commit(*a, std::move(b)).ok());
  EXPECT_EQ((log_size() - before) / frame, 7);
  EXPECT_EQ(
      RawCount(path_, "SELECT count(*) FROM decisions WHERE action_id = " + std::to_string(*a)), 1);
  // A decision of no action (a stop) is written at once, after what waits.
  Result<ActionId> next = bb->BeginAction({cell.session, "range.scan", "range", cell.object});
  ASSERT_TRUE(next.ok());
  Decision stop;
  stop.session = cell.session;
  stop.chooser = "rules";
  ASSERT_TRUE(bb->RecordDecision(stop).ok());
  EXPECT_EQ(RawCount(path_, "SELECT count(*) FROM decisions"), 2);
  EXPECT_EQ(RawCount(path_, "SELECT count(*) FROM actions WHERE state = 'running'"), 1);
}

// A process killed while an action runs, after the decision that chose it: the next open finds
// both in the lock file, stores them, and marks the action interrupted.
TEST_F(SqliteStoreTest, AKilledProcessLeavesItsRunningActionAndItsDecisionToTheNextOpen) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(fds[0]);
    auto bb = Blackboard::OpenFile(path_);
    if (!bb.ok()) _exit(2);
    Cell cell = MakeCell(**bb);
    Result<ActionId> a =
        (*bb)->BeginAction({cell.session, "tactile.trace_contour", "tactile", cell.surface});
    Decision d;
    d.session = cell.session;
    d.chooser = "operator";
    d.knowledge_source = "tactile.trace_contour";
    d.target = cell.surface;
    d.action = a.ok() ? *a : 0;
    d.explanation_json = R"({"operator":"trace it"})";
    if (!a.ok() || !(*bb)->RecordDecision(d).ok()) _exit(3);
    const int64_t id = *a;
    if (write(fds[1], &id, sizeof id) != sizeof id) _exit(4);
    pause();  // killed here, the action running
    _exit(5);
  }
  close(fds[1]);
  int64_t running = 0;
  ASSERT_EQ(read(fds[0], &running, sizeof running), static_cast<ssize_t>(sizeof running));
  close(fds[0]);
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(RawCount(path_, "SELECT count(*) FROM actions WHERE id = " + std::to_string(running)),
            0);  // it never reached the database

  auto bb = *Blackboard::OpenFile(path_);
  EXPECT_EQ(bb->interrupted_at_open(), std::vector<ActionId>{running});
  const Snapshot s = bb->snapshot();
  EXPECT_EQ(s->action(running)->state, ActionState::kInterrupted);
  EXPECT_EQ(s->action(running)->knowledge_source, "tactile.trace_contour");
  ASSERT_EQ(s->decision_count(), 1u);
  EXPECT_EQ(s->decision(1)->action, running);
  EXPECT_EQ(s->decision(1)->chooser, "operator");
  EXPECT_EQ(s->decision(1)->explanation_json, R"({"operator":"trace it"})");
  bb.reset();
  EXPECT_TRUE((*Blackboard::OpenFile(path_))->interrupted_at_open().empty());
}

// What the lock file holds is taken only when it continues the database: a damaged record, or
// one whose ids do not follow the database's (another database's, the file having been
// replaced), is left out and the open goes on.
TEST_F(SqliteStoreTest, ALockFileRecordThatDoesNotContinueTheDatabaseIsNotTaken) {
  {
    auto bb = *Blackboard::OpenFile(path_);
    MakeCell(*bb);
  }
  const int64_t actions = RawCount(path_, "SELECT count(*) FROM actions");
  Pending stale;
  Action a;
  a.id = actions + 5;  // not the next id
  a.seq = 1000;
  a.session = 1;
  a.knowledge_source = "range.scan";
  a.sensor = "range";
  stale.actions.push_back(a);
  for (const std::string& record : {EncodePending(stale), std::string("aex-pending 1 99 12\n{")}) {
    std::ofstream(path_ + "-aexlock", std::ios::binary | std::ios::trunc) << record;
    Result<std::unique_ptr<Blackboard>> bb = Blackboard::OpenFile(path_);
    ASSERT_TRUE(bb.ok()) << bb.status().ToString();
    EXPECT_TRUE((*bb)->interrupted_at_open().empty());
    EXPECT_EQ((*bb)->snapshot()->action_count(), static_cast<size_t>(actions));
  }
  EXPECT_EQ(RawCount(path_, "SELECT count(*) FROM actions"), actions);
}

// The seqs the actions table no longer indexes are checked when a database is loaded.
TEST_F(SqliteStoreTest, AnActionWhoseSeqWasChangedOutsideAexIsNamed) {
  {
    auto bb = *Blackboard::OpenFile(path_);
    Cell cell = MakeCell(*bb);
    RunAction(*bb, cell.session, "range.scan", "range", cell.object, ActionBatch());
  }
  RawExec(path_, "UPDATE actions SET seq = 1 WHERE id = 2");
  Result<std::unique_ptr<Blackboard>> bb = Blackboard::OpenFile(path_);
  ASSERT_FALSE(bb.ok());
  EXPECT_EQ(bb.status().code(), StatusCode::kCorrupt);
  EXPECT_NE(bb.status().message().find("action 2 has seq 1"), std::string::npos)
      << bb.status().message();
}

TEST_F(SqliteStoreTest, MissingFileWithoutCreateIsNotFound) {
  SqliteOptions no_create;
  no_create.create_if_missing = false;
  Result<std::unique_ptr<SqliteStore>> s = SqliteStore::Open(path_, no_create);
  EXPECT_EQ(s.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(s.status().message(), path_ + " does not exist (create_if_missing is false)");
}

}  // namespace
}  // namespace aex::blackboard
