// Descriptor writes per second through the blackboard (one durable transaction per action,
// as aexd writes them) when an action carries 1, 10 and 1,000 descriptors, in turn with the
// practical limit of this disk: a plain loop of prepared SQLite inserts into an equivalent table,
// one transaction per batch, same WAL and synchronous=FULL settings (BM_BlackboardAgainstPlain,
// the aim's figure). Beside it the blackboard alone, and again while a reader thread takes
// snapshots without pause (on this two-core machine it takes a core of its own), to show that
// reads do not hold writes up. Prints the ratios at the end.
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
#include "in_turn.h"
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

// One action of n descriptors through the blackboard, as aexd writes one; false when it failed.
bool CommitOne(Fixture& f, int n, int64_t i) {
  aex::Result<ActionId> a = f.bb->BeginAction({f.session, "range.scan", "range", f.object});
  if (!a.ok()) return false;
  ActionBatch b;
  for (int k = 0; k < n; ++k) {
    b.PostDescriptor(f.object, "object.position", Vec3(0.001 * k, 0.002 * (i % 100), 0.05));
  }
  return f.bb->Commit(*a, std::move(b)).ok();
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
    if (!CommitOne(f, n, i++)) state.SkipWithError("commit failed");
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

// The baseline: a plain loop of prepared inserts into an equivalent table, one transaction a
// batch.
class PlainInserts {
 public:
  explicit PlainInserts(const std::string& path) : path_(path) {
    sqlite3_open(path.c_str(), &db_);
    sqlite3_exec(db_,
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
    sqlite3_prepare_v2(db_,
                       "INSERT INTO descriptors VALUES (?, ?, 2, 'object.position', 'point', ?,"
                       " 'hypothesized', NULL, NULL, 'range.scan', 'range', ?, NULL, 0, 0)",
                       -1, &insert_, nullptr);
  }
  ~PlainInserts() {
    sqlite3_finalize(insert_);
    sqlite3_close(db_);
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + suffix);
  }
  // One batch of n; false when its commit failed.
  bool Batch(int n) {
    ++action_;
    char value[96];
    sqlite3_exec(db_, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
    for (int k = 0; k < n; ++k) {
      ++id_;
      const int len = std::snprintf(value, sizeof value, "[%.17g,%.17g,0.05]", 0.001 * k,
                                    0.002 * (action_ % 100));
      sqlite3_bind_int64(insert_, 1, id_);
      sqlite3_bind_int64(insert_, 2, id_);
      sqlite3_bind_text(insert_, 3, value, len, SQLITE_TRANSIENT);
      sqlite3_bind_int64(insert_, 4, action_);
      sqlite3_step(insert_);
      sqlite3_reset(insert_);
    }
    return sqlite3_exec(db_, "COMMIT", nullptr, nullptr, nullptr) == SQLITE_OK;
  }

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  int64_t id_ = 0, action_ = 0;
};

// The aim's figure: the blackboard and the plain loop one action each in turn (bench/in_turn.h).
// Counters: each side's descriptors per second, and their ratio.
void BM_BlackboardAgainstPlain(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::string path = FreshPath("paired");
  PlainInserts plain(FreshPath("paired-plain"));
  Fixture f = MakeFixture(path);
  int64_t i = 0;
  const aex::bench::InTurnTimes t = aex::bench::TimeInTurn(
      state, [&] { return plain.Batch(n); }, [&] { return CommitOne(f, n, i++); });
  const double items = static_cast<double>(state.iterations() * n);
  state.counters["plain_per_s"] = t.baseline_s > 0 ? items / t.baseline_s : 0;
  state.counters["blackboard_per_s"] = t.ours_s > 0 ? items / t.ours_s : 0;
  state.counters["ratio"] = t.ours_s > 0 ? t.baseline_s / t.ours_s : 0;
  f.bb.reset();
  for (const char* suffix : {"", "-wal", "-shm", "-aexlock"})
    std::filesystem::remove(path + suffix);
}

BENCHMARK(BM_BlackboardCommit)->Arg(1)->Arg(10)->Arg(1000)->UseRealTime();
BENCHMARK(BM_BlackboardCommitWhileReading)->Arg(1)->Arg(10)->Arg(1000)->UseRealTime();
BENCHMARK(BM_BlackboardAgainstPlain)->Arg(1)->Arg(10)->Arg(1000)->UseRealTime();

void PrintRatios(const aex::bench::RecordingReporter& r) {
  std::printf(
      "\ndescriptors per action | plain inserts/s | blackboard/s | ratio (in turn) | "
      "with a reader/s\n");
  for (const char* n : {"1", "10", "1000"}) {
    const std::string paired = "BM_BlackboardAgainstPlain/" + std::string(n) + "/real_time";
    const double read = r.Rate("BM_BlackboardCommitWhileReading/" + std::string(n) + "/real_time");
    std::printf("%22s | %15.0f | %12.0f | %15.2f | %15.0f\n", n, r.Counter(paired, "plain_per_s"),
                r.Counter(paired, "blackboard_per_s"), r.Counter(paired, "ratio"), read);
  }
}

}  // namespace

int main(int argc, char** argv) { return aex::bench::RunAndSummarize(argc, argv, PrintRatios); }
