// Descriptor writes per second through the blackboard (one durable transaction per action,
// as aexd writes them) when an action carries 1, 10 and 1,000 descriptors, side by side with
// the practical limit of this disk: a plain loop of prepared SQLite inserts into an
// equivalent table, one transaction per batch, same WAL and synchronous=FULL settings.
// A third series commits while a reader thread takes snapshots without pause (on this
// two-core machine it takes a core of its own), to show that reads do not hold writes up. Prints
// the ratios at the end.
#include <benchmark/benchmark.h>
#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "blackboard/blackboard.h"
#include "recording_reporter.h"

namespace {

using namespace aex::blackboard;
using aex::geometry::Vec3;

std::string FreshPath(const char* name) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("aex-bench-" + std::to_string(getpid()) + "-" + name + ".sqlite"))
                               .string();
  for (const char* suffix : {"", "-wal", "-shm", "-aexlock"}) {
    std::filesystem::remove(path + suffix);
  }
  return path;
}

struct Fixture {
  std::unique_ptr<Blackboard> bb;
  SessionId session = 0;
  EntityId object = 0;
};

Fixture MakeFixture(const std::string& path) {
  Fixture f;
  f.bb = std::move(*Blackboard::OpenFile(path));
  f.session = *f.bb->StartSession("bench");
  ActionId a = *f.bb->BeginAction({f.session, "bench.setup", "none", 0});
  ActionBatch b;
  EntityRef ws = b.NewEntity(EntityKind::kWorkspace, {}, "cell");
  b.NewEntity(EntityKind::kObject, ws, "o1");
  f.object = f.bb->Commit(a, std::move(b))->entities[1];
  return f;
}

void CommitActions(benchmark::State& state, int readers) {
  const int n = static_cast<int>(state.range(0));
  const std::string path = FreshPath(readers ? "store-readers" : "store");
  Fixture f = MakeFixture(path);
  std::atomic<bool> stop{false};
  std::atomic<int64_t> reads{0};
  std::vector<std::thread> threads;
  for (int r = 0; r < readers; ++r) {
    threads.emplace_back([&] {
      while (!stop.load(std::memory_order_relaxed)) {
        Snapshot s = f.bb->snapshot();
        benchmark::DoNotOptimize(s->Current(f.object, "object.position"));
        reads.fetch_add(1, std::memory_order_relaxed);
      }
    });
  }
  int64_t i = 0;
  for (auto _ : state) {
    ActionId a = *f.bb->BeginAction({f.session, "range.scan", "range", f.object});
    ActionBatch b;
    for (int k = 0; k < n; ++k) {
      b.PostDescriptor(f.object, "object.position", Vec3(0.001 * k, 0.002 * (i % 100), 0.05));
    }
    if (!f.bb->Commit(a, std::move(b)).ok()) state.SkipWithError("commit failed");
    ++i;
  }
  stop = true;
  for (auto& t : threads) t.join();
  state.SetItemsProcessed(state.iterations() * n);
  if (readers) {
    state.counters["snapshot_reads"] =
        benchmark::Counter(static_cast<double>(reads.load()), benchmark::Counter::kIsRate);
  }
  f.bb.reset();
  for (const char* suffix : {"", "-wal", "-shm", "-aexlock"})
    std::filesystem::remove(path + suffix);
}

void BM_BlackboardCommit(benchmark::State& state) { CommitActions(state, 0); }
void BM_BlackboardCommitWhileReading(benchmark::State& state) { CommitActions(state, 1); }

void BM_PlainSqliteInsert(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::string path = FreshPath("plain");
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  sqlite3_exec(db,
               "PRAGMA journal_mode = WAL; PRAGMA synchronous = FULL;"
               "CREATE TABLE descriptors (id INTEGER PRIMARY KEY, seq INTEGER NOT NULL UNIQUE,"
               " entity_id INTEGER NOT NULL, name TEXT NOT NULL, value_type TEXT NOT NULL,"
               " value_json TEXT NOT NULL, status TEXT NOT NULL, confidence REAL,"
               " covariance_json TEXT, knowledge_source TEXT NOT NULL, sensor TEXT NOT NULL,"
               " action_id INTEGER NOT NULL, supersedes_id INTEGER, time_s REAL NOT NULL,"
               " recorded_at REAL NOT NULL);"
               "CREATE INDEX d_by_entity ON descriptors(entity_id, name);"
               "CREATE INDEX d_by_action ON descriptors(action_id);",
               nullptr, nullptr, nullptr);
  sqlite3_stmt* insert = nullptr;
  sqlite3_prepare_v2(db,
                     "INSERT INTO descriptors VALUES (?, ?, 2, 'object.position', 'point', ?,"
                     " 'hypothesized', NULL, NULL, 'range.scan', 'range', ?, NULL, 0, 0)",
                     -1, &insert, nullptr);
  int64_t id = 0, action = 0;
  char value[96];
  for (auto _ : state) {
    ++action;
    sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
    for (int k = 0; k < n; ++k) {
      ++id;
      const int len = std::snprintf(value, sizeof value, "[%.17g,%.17g,0.05]", 0.001 * k,
                                    0.002 * (action % 100));
      sqlite3_bind_int64(insert, 1, id);
      sqlite3_bind_int64(insert, 2, id);
      sqlite3_bind_text(insert, 3, value, len, SQLITE_TRANSIENT);
      sqlite3_bind_int64(insert, 4, action);
      sqlite3_step(insert);
      sqlite3_reset(insert);
    }
    if (sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr) != SQLITE_OK) {
      state.SkipWithError("commit failed");
    }
  }
  state.SetItemsProcessed(state.iterations() * n);
  sqlite3_finalize(insert);
  sqlite3_close(db);
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
}

BENCHMARK(BM_PlainSqliteInsert)->Arg(1)->Arg(10)->Arg(1000)->UseRealTime();
BENCHMARK(BM_BlackboardCommit)->Arg(1)->Arg(10)->Arg(1000)->UseRealTime();
BENCHMARK(BM_BlackboardCommitWhileReading)->Arg(1)->Arg(10)->Arg(1000)->UseRealTime();

void PrintRatios(const aex::bench::RecordingReporter& r) {
  std::printf(
      "\ndescriptors per action | plain inserts/s | blackboard/s | ratio | with a reader/s | "
      "ratio\n");
  for (const char* n : {"1", "10", "1000"}) {
    const double plain = r.Rate("BM_PlainSqliteInsert/" + std::string(n) + "/real_time");
    const double store = r.Rate("BM_BlackboardCommit/" + std::string(n) + "/real_time");
    const double read = r.Rate("BM_BlackboardCommitWhileReading/" + std::string(n) + "/real_time");
    std::printf("%22s | %15.0f | %12.0f | %5.2f | %15.0f | %5.2f\n", n, plain, store,
                plain > 0 ? store / plain : 0.0, read, store > 0 ? read / store : 0.0);
  }
}

}  // namespace

int main(int argc, char** argv) { return aex::bench::RunAndSummarize(argc, argv, PrintRatios); }
