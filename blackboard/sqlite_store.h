// SqliteStore: the blackboard persisted in one SQLite database file, readable afterwards
// with the stock sqlite3 tool (docs/schema.md lists the tables and views).
//
// Opening applies the schema migrations that the file lacks, inside one transaction, and
// refuses a file that is not an SQLite database, one that belongs to another application, one
// that fails SQLite's integrity check, and one written by a newer aex (schema version above
// this build's); in each case the file is left untouched. The database runs in WAL mode, so
// other programs may read it while aexd writes, and every action commits with
// synchronous=FULL (durable once CommitAction returns). One process at a time may open a
// database for writing: a lock file "<path>-aexlock" held with flock(2) says which. The lock
// file also holds, until the action commits, the start of the running action and the decision
// that chose it (blackboard/pending.h): an action is one transaction, and an open after a
// killed process stores them from there (the action marked interrupted by the blackboard).
//
// Thread-safe: writes are serialized on one connection; ReadObservation uses a second,
// read-only connection and does not wait for writes.
#pragma once

#include <memory>
#include <string>

#include "blackboard/store.h"

namespace aex::blackboard {

struct SqliteOptions {
  // When false, opening a path that does not exist is a NotFound error.
  bool create_if_missing = true;
  // How long to wait for a lock held by another connection before giving up.
  int busy_timeout_ms = 2000;
  // When > 0, the database refuses to grow beyond about this size: writes that would need
  // more space fail with ResourceExhausted, as on a full disk.
  int64_t max_size_bytes = 0;
};

class SqliteStore final : public Store {
 public:
  static Result<std::unique_ptr<SqliteStore>> Open(const std::string& path,
                                                   const SqliteOptions& options = {});
  ~SqliteStore() override;

  SqliteStore(const SqliteStore&) = delete;
  SqliteStore& operator=(const SqliteStore&) = delete;

  // The schema version of the open database (this build's latest once opened).
  int schema_version() const;

  Result<StoredData> Load() override;
  Status AddSession(const Session& session) override;
  Status StartAction(const Action& action) override;
  Status CommitAction(const ActionCommit& commit) override;
  Status AddDecision(const Decision& decision) override;
  Result<Observation> ReadObservation(ObservationId id) const override;
  std::string Describe() const override;

  // The application id aex writes into the database header ("AEX1").
  static constexpr int32_t kApplicationId = 0x41455831;

 private:
  struct Impl;
  explicit SqliteStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace aex::blackboard
