#include "blackboard/sqlite_store.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>

#include "blackboard/pending.h"
#include "schema/migrations.h"

namespace aex::blackboard {

namespace {

using nlohmann::json;

struct DbCloser {
  void operator()(sqlite3* db) const { sqlite3_close_v2(db); }
};
using DbPtr = std::unique_ptr<sqlite3, DbCloser>;

// Turns an SQLite result code into a Status that says what was being done and, where there
// is one, what a person can do about it.
Status SqliteError(sqlite3* db, int rc, const std::string& path, const std::string& doing) {
  const int primary = rc & 0xff;
  std::string detail = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  std::string where = path + ": " + doing + ": " + detail;
  switch (primary) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return Unavailable(where +
                         " (the database is locked by another process; close the "
                         "program that holds it, or try again)");
    case SQLITE_FULL:
      return Status(StatusCode::kResourceExhausted,
                    where +
                        " (free disk space or raise the size limit; what was committed "
                        "before is intact)");
    case SQLITE_NOTADB:
    case SQLITE_CORRUPT:
      return Corrupt(where +
                     " (the file is damaged or not an aex blackboard; restore it from "
                     "a backup or start a new one)");
    case SQLITE_IOERR:
    case SQLITE_CANTOPEN:
    case SQLITE_READONLY:
    case SQLITE_PERM:
      return IoError(where);
    case SQLITE_CONSTRAINT:
      return Corrupt(where +
                     " (a stored record contradicts a new one; was the database edited "
                     "by hand?)");
    default:
      return Internal(where);
  }
}

// A prepared statement. Columns and parameters count from 0 and 1, as in SQLite.
class Stmt {
 public:
  Stmt() = default;
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  ~Stmt() { sqlite3_finalize(stmt_); }

  Status Prepare(sqlite3* db, const std::string& path, const char* sql) {
    db_ = db;
    path_ = &path;
    const int rc = sqlite3_prepare_v3(db, sql, -1, SQLITE_PREPARE_PERSISTENT, &stmt_, nullptr);
    if (rc != SQLITE_OK) return SqliteError(db, rc, path, std::string("preparing ") + sql);
    return Status::Ok();
  }

  Stmt& Bind(int i, int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  Stmt& Bind(int i, double v) {
    sqlite3_bind_double(stmt_, i, v);
    return *this;
  }
  // Text and blobs are bound without a copy: they must outlive the next Run() or Next(),
  // which every caller here does by binding and running in one statement.
  Stmt& Bind(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_STATIC);
    return *this;
  }
  Stmt& Bind(int i, const char* v) {
    sqlite3_bind_text(stmt_, i, v, -1, SQLITE_STATIC);
    return *this;
  }
  Stmt& BindBlob(int i, const std::vector<uint8_t>& v) {
    sqlite3_bind_blob(stmt_, i, v.empty() ? "" : static_cast<const void*>(v.data()),
                      static_cast<int>(v.size()), SQLITE_STATIC);
    return *this;
  }
  Stmt& BindNull(int i) {
    sqlite3_bind_null(stmt_, i);
    return *this;
  }
  // An id of 0 ("none") is stored as NULL.
  Stmt& BindId(int i, int64_t id) { return id == 0 ? BindNull(i) : Bind(i, id); }

  // Runs a statement that returns no rows.
  Status Run(const char* doing) {
    const int rc = sqlite3_step(stmt_);
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
    if (rc != SQLITE_DONE) return SqliteError(db_, rc, *path_, doing);
    return Status::Ok();
  }

  // Steps a query: true with a row, false at the end; errors go to *status.
  bool Next(Status* status, const char* doing) {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc != SQLITE_DONE) *status = SqliteError(db_, rc, *path_, doing);
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
    return false;
  }
  void Reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }

  int64_t Int(int c) const { return sqlite3_column_int64(stmt_, c); }
  double Real(int c) const { return sqlite3_column_double(stmt_, c); }
  bool IsNull(int c) const { return sqlite3_column_type(stmt_, c) == SQLITE_NULL; }
  std::string Text(int c) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, c));
    return p ? std::string(p, sqlite3_column_bytes(stmt_, c)) : std::string();
  }
  std::vector<uint8_t> Blob(int c) const {
    const auto* p = static_cast<const uint8_t*>(sqlite3_column_blob(stmt_, c));
    const int n = sqlite3_column_bytes(stmt_, c);
    return p ? std::vector<uint8_t>(p, p + n) : std::vector<uint8_t>();
  }

 private:
  sqlite3* db_ = nullptr;
  const std::string* path_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
};

Status Exec(sqlite3* db, const std::string& path, const std::string& sql, const char* doing) {
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  if (error) sqlite3_free(error);
  if (rc != SQLITE_OK) return SqliteError(db, rc, path, doing);
  return Status::Ok();
}

// A write transaction (BEGIN IMMEDIATE) that rolls back unless committed. Never throws.
class Transaction {
 public:
  Transaction(sqlite3* db, const std::string& path) : db_(db), path_(path) {}
  ~Transaction() {
    if (open_ && !sqlite3_get_autocommit(db_))
      sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  Status Begin() {
    AEX_RETURN_IF_ERROR(Exec(db_, path_, "BEGIN IMMEDIATE", "starting a write transaction"));
    open_ = true;
    return Status::Ok();
  }
  Status Commit() {
    AEX_RETURN_IF_ERROR(Exec(db_, path_, "COMMIT", "committing"));
    open_ = false;
    return Status::Ok();
  }

 private:
  sqlite3* db_;
  const std::string& path_;
  bool open_ = false;
};

// Reads one integer from a query with one row and column.
Result<int64_t> QueryInt(sqlite3* db, const std::string& path, const char* sql) {
  Stmt s;
  AEX_RETURN_IF_ERROR(s.Prepare(db, path, sql));
  Status st;
  if (!s.Next(&st, sql)) {
    if (!st.ok()) return st;
    return Internal(path + ": " + sql + " returned no row");
  }
  const int64_t v = s.Int(0);
  s.Reset();
  return v;
}

std::string PoseJson(const std::optional<geometry::Pose>& pose) {
  if (!pose) return {};
  const auto& q = pose->rotation();
  const auto& t = pose->translation();
  return json{{"position", {t.x(), t.y(), t.z()}},
              {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}}
      .dump();
}

std::optional<geometry::Pose> ParsePose(const std::string& text) {
  if (text.empty()) return std::nullopt;
  const json j = json::parse(text, nullptr, false);
  if (!j.is_object() || !j.contains("position") || !j.contains("quaternion_wxyz")) {
    return std::nullopt;
  }
  const auto& p = j["position"];
  const auto& q = j["quaternion_wxyz"];
  if (!p.is_array() || p.size() != 3 || !q.is_array() || q.size() != 4) return std::nullopt;
  return geometry::Pose(Eigen::Quaterniond(q[0].get<double>(), q[1].get<double>(),
                                           q[2].get<double>(), q[3].get<double>()),
                        geometry::Vec3(p[0].get<double>(), p[1].get<double>(), p[2].get<double>()));
}

std::string CovarianceJson(const std::vector<double>& c) {
  return c.empty() ? std::string() : json(c).dump();
}

bool FileStartsLikeSqlite(const std::string& path, bool* empty) {
  std::ifstream in(path, std::ios::binary);
  std::array<char, 16> head{};
  in.read(head.data(), head.size());
  *empty = in.gcount() == 0;
  return in.gcount() == 16 && std::memcmp(head.data(), "SQLite format 3\0", 16) == 0;
}

}  // namespace

// Holds the flock(2) on "<path>-aexlock" until destroyed.
struct LockFile {
  int fd = -1;
  ~LockFile() {
    if (fd >= 0) close(fd);
  }
};

// Members are destroyed in reverse order: statements first, then the connections, then the
// lock, so that no other process can take the database while it is still being closed.
struct SqliteStore::Impl {
  std::string path;
  LockFile lock;
  DbPtr db;  // the writer's connection
  mutable std::mutex write_mu;
  DbPtr reader;  // read-only connection for observation bytes
  mutable std::mutex read_mu;
  int version = 0;

  // Actions started and decisions made that the next transaction writes first (see
  // blackboard/pending.h); recorded in the lock file meanwhile. Guarded by write_mu.
  Pending pending;

  Stmt insert_session, insert_action, finish_action, insert_entity, insert_observation,
      insert_descriptor, insert_status, insert_decision, synchronous_normal, synchronous_full;
  mutable Stmt read_observation;

  // What is pending into the database, everything into the database file and the log emptied:
  // once closed, the file alone holds the data (while open, the log keeps its space to be
  // written over instead of grown). An action still running is stored as such, and the next
  // open marks it interrupted.
  ~Impl() {
    if (!db) return;
    if (!pending.empty() && WritePendingAlone().ok()) (void)RecordPending();
    sqlite3_wal_checkpoint_v2(db.get(), nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr);
  }

  Status Migrate();
  Status PrepareStatements();
  Status InsertObservation(const Observation& o);
  Status InsertDescriptor(const Descriptor& d);
  Status InsertStatus(const StatusChange& s);
  Status InsertEntity(const Entity& e);
  Status InsertAction(const Action& a);
  Status InsertDecision(const Decision& d);
  // Inserts the pending rows, inside the caller's transaction (`pending` is kept: the
  // transaction may yet roll back).
  Status WritePending();
  // The pending rows in a transaction of their own, without an fsync.
  Status WritePendingAlone();
  // `pending` into the lock file, over what it held. Errors: the write failed.
  Status RecordPending();
  // At open: the rows a killed process left in the lock file, into the database.
  Status RecoverPending();
};

SqliteStore::SqliteStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

SqliteStore::~SqliteStore() = default;

Result<std::unique_ptr<SqliteStore>> SqliteStore::Open(const std::string& given,
                                                       const SqliteOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // One file, whatever the path it is reached by: the lock and the database are taken at the
  // file's real path, so two processes reaching it through a symlink exclude each other.
  const fs::path real = fs::weakly_canonical(given, ec);
  const std::string path = ec ? given : real.string();
  const bool exists = fs::exists(path, ec);
  if (!exists) {
    const fs::path dir = fs::path(path).parent_path();
    if (!dir.empty() && !fs::is_directory(dir, ec)) {
      return NotFound(given + ": the directory " + dir.string() +
                      " does not exist; create it or give another path");
    }
    if (options.create_if_missing && ::access(dir.empty() ? "." : dir.c_str(), W_OK) != 0) {
      return IoError(given + ": cannot create the database in " + dir.string() + " (" +
                     std::strerror(errno) + "); give a writable location");
    }
  }
  if (!exists && !options.create_if_missing) {
    return NotFound(path + " does not exist (create_if_missing is false)");
  }
  if (exists) {
    if (fs::is_directory(path, ec))
      return InvalidArgument(path + " is a directory, not a database file");
    bool empty = false;
    if (!FileStartsLikeSqlite(path, &empty) && !empty) {
      return Corrupt(path +
                     " is not an SQLite database (its header is not 'SQLite format 3'); "
                     "expected an aex blackboard. The file was left untouched.");
    }
  }

  auto impl = std::make_unique<Impl>();
  impl->path = path;

  const std::string lock_path = path + "-aexlock";
  impl->lock.fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (impl->lock.fd < 0) {
    return IoError(lock_path + ": cannot create the lock file: " + std::strerror(errno));
  }
  if (flock(impl->lock.fd, LOCK_EX | LOCK_NB) != 0) {
    return Unavailable(path + " is open for writing in another aex process (" + lock_path +
                       " is locked); stop that process or use another database");
  }

  sqlite3* raw = nullptr;
  int rc =
      sqlite3_open_v2(path.c_str(), &raw,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  impl->db.reset(raw);
  if (rc != SQLITE_OK) return SqliteError(raw, rc, path, "opening");
  sqlite3_busy_timeout(raw, options.busy_timeout_ms);
  sqlite3_extended_result_codes(raw, 1);

  // What is this file? Reading the schema is the first thing that touches the pages.
  Result<int64_t> tables =
      QueryInt(raw, path, "SELECT count(*) FROM sqlite_master WHERE type = 'table'");
  if (!tables.ok()) return tables.status();
  Result<int64_t> app_id = QueryInt(raw, path, "PRAGMA application_id");
  if (!app_id.ok()) return app_id.status();
  if (*tables > 0 && *app_id != kApplicationId) {
    return Corrupt(path + " is an SQLite database of another application (it has " +
                   std::to_string(*tables) +
                   " tables but no aex schema); expected an aex blackboard. The file was "
                   "left untouched.");
  }
  if (*tables > 0) {
    Result<int64_t> v =
        QueryInt(raw, path, "SELECT COALESCE(MAX(version), 0) FROM aex_schema_version");
    if (!v.ok()) return v.status();
    if (*v > schema::LatestVersion()) {
      return Incompatible(path + " has schema version " + std::to_string(*v) +
                          ", newer than version " + std::to_string(schema::LatestVersion()) +
                          " that this aex supports; open it with a newer aex. The file was "
                          "left untouched.");
    }
    Stmt check;
    AEX_RETURN_IF_ERROR(check.Prepare(raw, path, "PRAGMA quick_check(1)"));
    Status st;
    std::string verdict = check.Next(&st, "checking integrity") ? check.Text(0) : "";
    check.Reset();
    AEX_RETURN_IF_ERROR(st);
    if (verdict != "ok") {
      return Corrupt(path + " failed SQLite's integrity check (" + verdict +
                     "); restore it from a backup or start a new database");
    }
  }

  AEX_RETURN_IF_ERROR(Exec(raw, path, "PRAGMA journal_mode = WAL", "switching to WAL mode"));
  // The -wal and -shm files stay when the database closes: a reader without write access to
  // the directory (an operator's `sqlite3 -readonly`) cannot open a WAL database without them.
  // While open, a checkpoint leaves the log's space (up to 4 MiB, a little more than the 1,000
  // pages after which SQLite checkpoints) to be written over: a log that grew again after each
  // checkpoint made every commit's fsync write the file's size too (0.36 -> 0.57 of plain
  // inserts for one descriptor an action). Emptied when the store closes (~Impl).
  int persist_wal = 1;
  sqlite3_file_control(raw, "main", SQLITE_FCNTL_PERSIST_WAL, &persist_wal);
  AEX_RETURN_IF_ERROR(Exec(raw, path, "PRAGMA journal_size_limit = 4194304", "limiting the WAL"));
  AEX_RETURN_IF_ERROR(Exec(raw, path, "PRAGMA synchronous = FULL", "setting synchronous"));
  if (options.max_size_bytes > 0) {
    Result<int64_t> page = QueryInt(raw, path, "PRAGMA page_size");
    if (!page.ok()) return page.status();
    const int64_t pages = std::max<int64_t>(1, options.max_size_bytes / *page);
    AEX_RETURN_IF_ERROR(
        Exec(raw, path, "PRAGMA max_page_count = " + std::to_string(pages), "limiting the size"));
  }
  // Foreign keys are off while the migrations run (and cannot be switched inside their
  // transaction): see Migrate.
  AEX_RETURN_IF_ERROR(Exec(raw, path, "PRAGMA foreign_keys = OFF", "disabling foreign keys"));
  AEX_RETURN_IF_ERROR(impl->Migrate());
  AEX_RETURN_IF_ERROR(Exec(raw, path, "PRAGMA foreign_keys = ON", "enabling foreign keys"));
  AEX_RETURN_IF_ERROR(impl->PrepareStatements());
  AEX_RETURN_IF_ERROR(impl->RecoverPending());

  rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr);
  impl->reader.reset(raw);
  if (rc != SQLITE_OK) return SqliteError(raw, rc, path, "opening the reader connection");
  sqlite3_busy_timeout(raw, options.busy_timeout_ms);
  AEX_RETURN_IF_ERROR(impl->read_observation.Prepare(
      raw, impl->path,
      "SELECT id, seq, action_id, kind, sensor, sensor_pose_json, encoding, meta_json, data "
      "FROM observations WHERE id = ?"));

  return std::unique_ptr<SqliteStore>(new SqliteStore(std::move(impl)));
}

Status SqliteStore::Impl::Migrate() {
  sqlite3* raw = db.get();
  Transaction txn(raw, path);
  AEX_RETURN_IF_ERROR(txn.Begin());
  AEX_RETURN_IF_ERROR(Exec(raw, path,
                           "CREATE TABLE IF NOT EXISTS aex_schema_version ("
                           " version INTEGER PRIMARY KEY, name TEXT NOT NULL,"
                           " applied_at REAL NOT NULL)",
                           "creating the schema version table"));
  Result<int64_t> current =
      QueryInt(raw, path, "SELECT COALESCE(MAX(version), 0) FROM aex_schema_version");
  if (!current.ok()) return current.status();
  Stmt record;
  AEX_RETURN_IF_ERROR(record.Prepare(raw, path,
                                     "INSERT INTO aex_schema_version (version, name, applied_at) "
                                     "VALUES (?, ?, (julianday('now') - 2440587.5) * 86400.0)"));
  int applied = 0;
  for (const schema::Migration& m : schema::Migrations()) {
    if (m.version <= *current) continue;
    ++applied;
    const std::string doing =
        "applying schema migration " + std::to_string(m.version) + " (" + std::string(m.name) + ")";
    AEX_RETURN_IF_ERROR(Exec(raw, path, std::string(m.sql), doing.c_str()));
    const std::string name(m.name);
    record.Bind(1, static_cast<int64_t>(m.version)).Bind(2, name);
    AEX_RETURN_IF_ERROR(record.Run(doing.c_str()));
  }
  // The migrations ran with foreign keys off (a table made again is dropped while others refer
  // to it); every reference must hold again before they count.
  if (applied > 0) {
    Stmt check;
    AEX_RETURN_IF_ERROR(check.Prepare(raw, path, "PRAGMA foreign_key_check"));
    Status st;
    if (check.Next(&st, "checking the foreign keys after the migrations")) {
      return Corrupt(path + ": after the schema migrations, a row of table " + check.Text(0) +
                     " (rowid " + std::to_string(check.Int(1)) + ") refers to a missing row of " +
                     check.Text(2) + "; the database was left as it was");
    }
    AEX_RETURN_IF_ERROR(st);
  }
  AEX_RETURN_IF_ERROR(Exec(raw, path, "PRAGMA application_id = " + std::to_string(kApplicationId),
                           "marking the file as an aex blackboard"));
  AEX_RETURN_IF_ERROR(Exec(raw, path,
                           "PRAGMA user_version = " + std::to_string(schema::LatestVersion()),
                           "recording the schema version"));
  AEX_RETURN_IF_ERROR(txn.Commit());
  version = schema::LatestVersion();
  return Status::Ok();
}

Status SqliteStore::Impl::PrepareStatements() {
  sqlite3* raw = db.get();
  AEX_RETURN_IF_ERROR(insert_session.Prepare(
      raw, path,
      "INSERT INTO sessions (id, seq, name, started_at, config_json) VALUES (?,?,?,?,?)"));
  AEX_RETURN_IF_ERROR(insert_action.Prepare(
      raw, path,
      "INSERT INTO actions (id, seq, session_id, knowledge_source, sensor, target_id, state,"
      " started_at) VALUES (?,?,?,?,?,?,?,?)"));
  AEX_RETURN_IF_ERROR(finish_action.Prepare(
      raw, path,
      "UPDATE actions SET state = ?, reason = ?, finished_at = ?, finished_seq = ?,"
      " robot_time_s = ?, descriptor_count = ?, failure = ? WHERE id = ? AND state = 'running'"));
  AEX_RETURN_IF_ERROR(insert_entity.Prepare(
      raw, path,
      "INSERT INTO entities (id, seq, kind, parent_id, label, action_id) VALUES (?,?,?,?,?,?)"));
  AEX_RETURN_IF_ERROR(insert_observation.Prepare(
      raw, path,
      "INSERT INTO observations (id, seq, action_id, kind, sensor, sensor_pose_json, encoding,"
      " meta_json, data) VALUES (?,?,?,?,?,?,?,?,?)"));
  AEX_RETURN_IF_ERROR(insert_descriptor.Prepare(
      raw, path,
      "INSERT INTO descriptors (id, seq, entity_id, name, value_type, value_json, status,"
      " confidence, covariance_json, knowledge_source, sensor, action_id, supersedes_id, time_s,"
      " recorded_at) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)"));
  AEX_RETURN_IF_ERROR(insert_status.Prepare(
      raw, path,
      "INSERT INTO descriptor_status (seq, descriptor_id, status, action_id, reason)"
      " VALUES (?,?,?,?,?)"));
  AEX_RETURN_IF_ERROR(synchronous_normal.Prepare(raw, path, "PRAGMA synchronous = NORMAL"));
  AEX_RETURN_IF_ERROR(synchronous_full.Prepare(raw, path, "PRAGMA synchronous = FULL"));
  AEX_RETURN_IF_ERROR(insert_decision.Prepare(
      raw, path,
      "INSERT INTO decisions (id, seq, session_id, decided_at, chooser, knowledge_source,"
      " target_id, action_id, explanation_json) VALUES (?,?,?,?,?,?,?,?,?)"));
  return Status::Ok();
}

int SqliteStore::schema_version() const { return impl_->version; }

std::string SqliteStore::Describe() const { return "sqlite:" + impl_->path; }

Status SqliteStore::AddSession(const Session& s) {
  std::lock_guard<std::mutex> lock(impl_->write_mu);
  Transaction txn(impl_->db.get(), impl_->path);
  AEX_RETURN_IF_ERROR(txn.Begin());
  AEX_RETURN_IF_ERROR(impl_->WritePending());
  impl_->insert_session.Bind(1, s.id)
      .Bind(2, s.seq)
      .Bind(3, s.name)
      .Bind(4, s.started_at)
      .Bind(5, s.config_json);
  AEX_RETURN_IF_ERROR(impl_->insert_session.Run("storing a session"));
  AEX_RETURN_IF_ERROR(txn.Commit());
  impl_->pending = Pending();
  return impl_->RecordPending();
}

Status SqliteStore::Impl::InsertAction(const Action& a) {
  insert_action.Bind(1, a.id)
      .Bind(2, a.seq)
      .BindId(3, a.session)
      .Bind(4, a.knowledge_source)
      .Bind(5, a.sensor)
      .BindId(6, a.target)
      .Bind(7, Name(ActionState::kRunning))
      .Bind(8, a.started_at);
  return insert_action.Run("storing the start of an action");
}

Status SqliteStore::Impl::InsertDecision(const Decision& d) {
  insert_decision.Bind(1, d.id)
      .Bind(2, d.seq)
      .BindId(3, d.session)
      .Bind(4, d.decided_at)
      .Bind(5, d.chooser)
      .Bind(6, d.knowledge_source)
      .BindId(7, d.target)
      .BindId(8, d.action)
      .Bind(9, d.explanation_json);
  return insert_decision.Run("storing a decision");
}

Status SqliteStore::Impl::WritePending() {
  for (const Action& a : pending.actions) AEX_RETURN_IF_ERROR(InsertAction(a));
  for (const Decision& d : pending.decisions) AEX_RETURN_IF_ERROR(InsertDecision(d));
  return Status::Ok();
}

// Rows that must outlive the process but need not wait for the disk: with synchronous = NORMAL
// a WAL commit is written to the log without an fsync, so a killed process leaves it there, and
// the next FULL commit's fsync of the log (which holds every frame before its own) makes it
// durable.
Status SqliteStore::Impl::WritePendingAlone() {
  AEX_RETURN_IF_ERROR(synchronous_normal.Run("setting synchronous"));
  Status written;
  {
    Transaction txn(db.get(), path);
    written = txn.Begin();
    if (written.ok()) written = WritePending();
    if (written.ok()) written = txn.Commit();
  }
  AEX_RETURN_IF_ERROR(synchronous_full.Run("setting synchronous"));
  if (written.ok()) pending = Pending();
  return written;
}

Status SqliteStore::Impl::RecordPending() {
  // Nothing pending: an empty line, which decodes to nothing (what follows it in the file is old).
  const std::string text = pending.empty() ? std::string("\n") : EncodePending(pending);
  const ssize_t n = ::pwrite(lock.fd, text.data(), text.size(), 0);
  if (n != static_cast<ssize_t>(text.size())) {
    return IoError(path + "-aexlock: cannot record the start of an action: " +
                   (n < 0 ? std::strerror(errno) : "short write") +
                   " (free disk space; what was committed before is intact)");
  }
  return Status::Ok();
}

Status SqliteStore::Impl::RecoverPending() {
  std::string text;
  char buf[65536];
  for (off_t at = 0;;) {
    const ssize_t n = ::pread(lock.fd, buf, sizeof buf, at);
    if (n <= 0) break;
    text.append(buf, static_cast<size_t>(n));
    at += n;
  }
  std::optional<Pending> found = DecodePending(text);
  if (!found || found->empty()) return Status::Ok();
  // Only rows that continue the database are taken (the record of a process that died after
  // its last commit, but before it cleared the record, holds rows the database has).
  Result<int64_t> actions = QueryInt(db.get(), path, "SELECT COALESCE(MAX(id), 0) FROM actions");
  if (!actions.ok()) return actions.status();
  Result<int64_t> decisions =
      QueryInt(db.get(), path, "SELECT COALESCE(MAX(id), 0) FROM decisions");
  if (!decisions.ok()) return decisions.status();
  std::erase_if(found->actions, [&](const Action& a) { return a.id <= *actions; });
  std::erase_if(found->decisions, [&](const Decision& d) { return d.id <= *decisions; });
  bool dense = true;
  for (size_t i = 0; i < found->actions.size(); ++i) {
    dense = dense && found->actions[i].id == *actions + 1 + static_cast<int64_t>(i);
  }
  for (size_t i = 0; i < found->decisions.size(); ++i) {
    dense = dense && found->decisions[i].id == *decisions + 1 + static_cast<int64_t>(i);
  }
  // Rows that do not continue this database's ids, or that refer to what it does not hold (their
  // insert fails), are another database's (the file was replaced): left out, as a power loss
  // would have lost them.
  pending = dense ? std::move(*found) : Pending();
  if (!pending.empty() && !WritePendingAlone().ok()) pending = Pending();
  return RecordPending();
}

Status SqliteStore::StartAction(const Action& a) {
  std::lock_guard<std::mutex> lock(impl_->write_mu);
  impl_->pending.actions.push_back(a);
  Status recorded = impl_->RecordPending();
  if (!recorded.ok()) impl_->pending.actions.pop_back();
  return recorded;
}

Status SqliteStore::Impl::InsertEntity(const Entity& e) {
  insert_entity.Bind(1, e.id)
      .Bind(2, e.seq)
      .Bind(3, Name(e.kind))
      .BindId(4, e.parent)
      .Bind(5, e.label)
      .BindId(6, e.action);
  return insert_entity.Run("storing an entity");
}

Status SqliteStore::Impl::InsertObservation(const Observation& o) {
  const ObservationInfo& i = o.info;
  insert_observation.Bind(1, i.id)
      .Bind(2, i.seq)
      .Bind(3, i.action)
      .Bind(4, i.kind)
      .Bind(5, i.sensor);
  const std::string pose = PoseJson(i.sensor_pose);
  if (pose.empty())
    insert_observation.BindNull(6);
  else
    insert_observation.Bind(6, pose);
  insert_observation.Bind(7, i.encoding).Bind(8, i.meta_json).BindBlob(9, o.data);
  return insert_observation.Run("storing an observation");
}

Status SqliteStore::Impl::InsertDescriptor(const Descriptor& d) {
  Stmt& s = insert_descriptor;
  const std::string value = ToJson(d.value);
  s.Bind(1, d.id)
      .Bind(2, d.seq)
      .Bind(3, d.entity)
      .Bind(4, d.name)
      .Bind(5, Name(TypeOf(d.value)))
      .Bind(6, value)
      .Bind(7, Name(d.posted_status));
  if (d.uncertainty.confidence)
    s.Bind(8, *d.uncertainty.confidence);
  else
    s.BindNull(8);
  const std::string covariance = CovarianceJson(d.uncertainty.covariance);
  if (covariance.empty())
    s.BindNull(9);
  else
    s.Bind(9, covariance);
  s.Bind(10, d.provenance.knowledge_source)
      .Bind(11, d.provenance.sensor)
      .Bind(12, d.provenance.action)
      .BindId(13, d.supersedes)
      .Bind(14, d.time_s)
      .Bind(15, d.recorded_at);
  return s.Run("storing a descriptor");
}

Status SqliteStore::Impl::InsertStatus(const StatusChange& c) {
  insert_status.Bind(1, c.seq)
      .Bind(2, c.descriptor)
      .Bind(3, Name(c.status))
      .BindId(4, c.action)
      .Bind(5, c.reason);
  return insert_status.Run("storing a status change");
}

Status SqliteStore::CommitAction(const ActionCommit& commit) {
  std::lock_guard<std::mutex> lock(impl_->write_mu);
  Transaction txn(impl_->db.get(), impl_->path);
  AEX_RETURN_IF_ERROR(txn.Begin());
  AEX_RETURN_IF_ERROR(impl_->WritePending());
  const Action& a = commit.action;
  impl_->finish_action.Bind(1, Name(a.state))
      .Bind(2, a.reason)
      .Bind(3, a.finished_at)
      .Bind(4, a.finished_seq)
      .Bind(5, a.robot_time_s)
      .Bind(6, a.descriptor_count)
      .Bind(7, Name(a.failure))
      .Bind(8, a.id);
  AEX_RETURN_IF_ERROR(impl_->finish_action.Run("storing the outcome of an action"));
  if (sqlite3_changes(impl_->db.get()) != 1) {
    return FailedPrecondition(impl_->path + ": action " + std::to_string(a.id) +
                              " is not running in the database");
  }
  for (const Entity& e : commit.entities) AEX_RETURN_IF_ERROR(impl_->InsertEntity(e));
  for (const Observation& o : commit.observations) AEX_RETURN_IF_ERROR(impl_->InsertObservation(o));
  for (const Descriptor& d : commit.descriptors) AEX_RETURN_IF_ERROR(impl_->InsertDescriptor(d));
  for (const StatusChange& c : commit.status_changes) AEX_RETURN_IF_ERROR(impl_->InsertStatus(c));
  AEX_RETURN_IF_ERROR(txn.Commit());
  impl_->pending = Pending();
  // Committed: a failure to clear the record loses nothing (the next open skips the rows the
  // database holds).
  (void)impl_->RecordPending();
  return Status::Ok();
}

Status SqliteStore::AddDecision(const Decision& d) {
  std::lock_guard<std::mutex> lock(impl_->write_mu);
  Pending& pending = impl_->pending;
  const bool of_pending = std::any_of(pending.actions.begin(), pending.actions.end(),
                                      [&](const Action& a) { return a.id == d.action; });
  if (of_pending) {  // written with its action
    pending.decisions.push_back(d);
    Status recorded = impl_->RecordPending();
    if (!recorded.ok()) pending.decisions.pop_back();
    return recorded;
  }
  // Not an action's (a decision to stop): now, after what is pending, without an fsync.
  const bool recorded = !pending.empty();
  pending.decisions.push_back(d);
  Status written = impl_->WritePendingAlone();
  if (!written.ok()) {
    pending.decisions.pop_back();
    return written;
  }
  return recorded ? impl_->RecordPending() : Status::Ok();
}

Result<Observation> SqliteStore::ReadObservation(ObservationId id) const {
  std::lock_guard<std::mutex> lock(impl_->read_mu);
  Stmt& s = impl_->read_observation;
  s.Bind(1, id);
  Status st;
  if (!s.Next(&st, "reading an observation")) {
    if (!st.ok()) return st;
    return NotFound("observation " + std::to_string(id) + " does not exist");
  }
  Observation o;
  o.info.id = s.Int(0);
  o.info.seq = s.Int(1);
  o.info.action = s.Int(2);
  o.info.kind = s.Text(3);
  o.info.sensor = s.Text(4);
  o.info.sensor_pose = ParsePose(s.Text(5));
  o.info.encoding = s.Text(6);
  o.info.meta_json = s.Text(7);
  o.data = s.Blob(8);
  o.info.size_bytes = static_cast<int64_t>(o.data.size());
  s.Reset();
  return o;
}

namespace {

// Checks that ids run 1, 2, 3, ... so that the in-memory state can index by id.
Status CheckDense(const std::string& path, const char* table, int64_t id, size_t index) {
  if (id != static_cast<int64_t>(index) + 1) {
    return Corrupt(path + ": table " + table + " has id " + std::to_string(id) + " where id " +
                   std::to_string(index + 1) +
                   " was expected (rows were deleted outside aex); restore from a backup");
  }
  return Status::Ok();
}

}  // namespace

Result<StoredData> SqliteStore::Load() {
  std::lock_guard<std::mutex> lock(impl_->write_mu);
  sqlite3* raw = impl_->db.get();
  const std::string& path = impl_->path;
  StoredData out;
  Status st;

  // One read transaction, so the load sees one consistent version.
  AEX_RETURN_IF_ERROR(Exec(raw, path, "BEGIN", "starting to load"));
  struct EndRead {
    sqlite3* db;
    ~EndRead() { sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr); }
  } end_read{raw};

  {
    Stmt s;
    AEX_RETURN_IF_ERROR(s.Prepare(
        raw, path, "SELECT id, seq, name, started_at, config_json FROM sessions ORDER BY id"));
    while (s.Next(&st, "loading sessions")) {
      Session x{s.Int(0), s.Int(1), s.Text(2), s.Real(3), s.Text(4)};
      AEX_RETURN_IF_ERROR(CheckDense(path, "sessions", x.id, out.sessions.size()));
      out.sessions.push_back(std::move(x));
    }
    AEX_RETURN_IF_ERROR(st);
  }
  {
    Stmt s;
    AEX_RETURN_IF_ERROR(
        s.Prepare(raw, path,
                  "SELECT id, seq, session_id, knowledge_source, sensor, target_id, state, reason,"
                  "  started_at, finished_at, finished_seq, robot_time_s, descriptor_count, failure"
                  " FROM actions ORDER BY id"));
    while (s.Next(&st, "loading actions")) {
      Action a;
      a.id = s.Int(0);
      a.seq = s.Int(1);
      a.session = s.Int(2);
      a.knowledge_source = s.Text(3);
      a.sensor = s.Text(4);
      a.target = s.Int(5);
      const auto state = ParseActionState(s.Text(6));
      if (!state)
        return Corrupt(path + ": action " + std::to_string(a.id) + " has unknown state '" +
                       s.Text(6) + "'");
      a.state = *state;
      a.reason = s.Text(7);
      a.started_at = s.Real(8);
      a.finished_at = s.Real(9);
      a.finished_seq = s.Int(10);
      a.robot_time_s = s.Real(11);
      a.descriptor_count = s.Int(12);
      const auto failure = ParseFailureKind(s.Text(13));
      if (!failure) {
        return Corrupt(path + ": action " + std::to_string(a.id) + " has unknown failure kind '" +
                       s.Text(13) + "'");
      }
      a.failure = *failure;
      AEX_RETURN_IF_ERROR(CheckDense(path, "actions", a.id, out.actions.size()));
      // Unique by construction (one counter), which the table no longer indexes (schema 3).
      const int64_t after = out.actions.empty() ? 0 : out.actions.back().seq;
      if (a.seq <= after || (a.finished_seq != 0 && a.finished_seq <= a.seq)) {
        return Corrupt(path + ": action " + std::to_string(a.id) + " has seq " +
                       std::to_string(a.seq) + " (finished " + std::to_string(a.finished_seq) +
                       ") where a seq above " + std::to_string(after) +
                       " and a later finish were expected (rows were changed outside aex); "
                       "restore from a backup");
      }
      out.actions.push_back(std::move(a));
    }
    AEX_RETURN_IF_ERROR(st);
  }
  {
    Stmt s;
    AEX_RETURN_IF_ERROR(s.Prepare(
        raw, path, "SELECT id, seq, kind, parent_id, label, action_id FROM entities ORDER BY id"));
    while (s.Next(&st, "loading entities")) {
      Entity e;
      e.id = s.Int(0);
      e.seq = s.Int(1);
      const auto kind = ParseEntityKind(s.Text(2));
      if (!kind) return Corrupt(path + ": entity " + std::to_string(e.id) + " has unknown kind");
      e.kind = *kind;
      e.parent = s.Int(3);
      e.label = s.Text(4);
      e.action = s.Int(5);
      AEX_RETURN_IF_ERROR(CheckDense(path, "entities", e.id, out.entities.size()));
      out.entities.push_back(std::move(e));
    }
    AEX_RETURN_IF_ERROR(st);
  }
  {
    Stmt s;
    AEX_RETURN_IF_ERROR(
        s.Prepare(raw, path,
                  "SELECT id, seq, action_id, kind, sensor, sensor_pose_json, encoding, meta_json,"
                  " length(data) FROM observations ORDER BY id"));
    while (s.Next(&st, "loading observations")) {
      ObservationInfo o;
      o.id = s.Int(0);
      o.seq = s.Int(1);
      o.action = s.Int(2);
      o.kind = s.Text(3);
      o.sensor = s.Text(4);
      o.sensor_pose = ParsePose(s.Text(5));
      o.encoding = s.Text(6);
      o.meta_json = s.Text(7);
      o.size_bytes = s.Int(8);
      AEX_RETURN_IF_ERROR(CheckDense(path, "observations", o.id, out.observations.size()));
      out.observations.push_back(std::move(o));
    }
    AEX_RETURN_IF_ERROR(st);
  }
  {
    Stmt s;
    AEX_RETURN_IF_ERROR(
        s.Prepare(raw, path,
                  "SELECT id, seq, entity_id, name, value_type, value_json, status, confidence,"
                  " covariance_json, knowledge_source, sensor, action_id, supersedes_id, time_s,"
                  " recorded_at FROM descriptors ORDER BY id"));
    while (s.Next(&st, "loading descriptors")) {
      Descriptor d;
      d.id = s.Int(0);
      d.seq = s.Int(1);
      d.entity = s.Int(2);
      d.name = s.Text(3);
      const std::string where = path + ": descriptor " + std::to_string(d.id);
      const auto type = ParseValueType(s.Text(4));
      if (!type) return Corrupt(where + " has unknown value type '" + s.Text(4) + "'");
      Result<Value> value = FromJson(*type, s.Text(5));
      if (!value.ok()) return Corrupt(where + ": " + value.status().message());
      d.value = std::move(value).value();
      const auto status = ParseDescriptorStatus(s.Text(6));
      if (!status) return Corrupt(where + " has unknown status '" + s.Text(6) + "'");
      d.status = d.posted_status = *status;
      if (!s.IsNull(7)) d.uncertainty.confidence = s.Real(7);
      if (!s.IsNull(8)) {
        const json c = json::parse(s.Text(8), nullptr, false);
        if (!c.is_array()) return Corrupt(where + " has a malformed covariance");
        for (const json& x : c) {
          if (!x.is_number()) return Corrupt(where + " has a malformed covariance");
          d.uncertainty.covariance.push_back(x.get<double>());
        }
      }
      d.provenance = Provenance{s.Text(9), s.Text(10), s.Int(11)};
      d.supersedes = s.Int(12);
      d.time_s = s.Real(13);
      d.recorded_at = s.Real(14);
      AEX_RETURN_IF_ERROR(CheckDense(path, "descriptors", d.id, out.descriptors.size()));
      out.descriptors.push_back(std::move(d));
    }
    AEX_RETURN_IF_ERROR(st);
  }
  {
    Stmt s;
    AEX_RETURN_IF_ERROR(s.Prepare(raw, path,
                                  "SELECT seq, descriptor_id, status, action_id, reason FROM "
                                  "descriptor_status ORDER BY seq"));
    while (s.Next(&st, "loading status changes")) {
      StatusChange c;
      c.seq = s.Int(0);
      c.descriptor = s.Int(1);
      const auto status = ParseDescriptorStatus(s.Text(2));
      if (!status)
        return Corrupt(path + ": a status change has unknown status '" + s.Text(2) + "'");
      c.status = *status;
      c.action = s.Int(3);
      c.reason = s.Text(4);
      out.status_changes.push_back(std::move(c));
    }
    AEX_RETURN_IF_ERROR(st);
  }
  {
    Stmt s;
    AEX_RETURN_IF_ERROR(
        s.Prepare(raw, path,
                  "SELECT id, seq, session_id, decided_at, chooser, knowledge_source, target_id,"
                  " action_id, explanation_json FROM decisions ORDER BY id"));
    while (s.Next(&st, "loading decisions")) {
      Decision d{s.Int(0),  s.Int(1), s.Int(2), s.Real(3), s.Text(4),
                 s.Text(5), s.Int(6), s.Int(7), s.Text(8)};
      AEX_RETURN_IF_ERROR(CheckDense(path, "decisions", d.id, out.decisions.size()));
      out.decisions.push_back(std::move(d));
    }
    AEX_RETURN_IF_ERROR(st);
  }
  return out;
}

}  // namespace aex::blackboard
