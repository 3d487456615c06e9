// Store: where the blackboard's records persist. The blackboard keeps the live state in
// memory and writes every change through a Store first; a change the store refuses is not
// applied, so memory and storage never disagree.
//
// Implementations: SqliteStore (the product), MemoryStore (tests, and a scratch blackboard).
// A Store is used by one writer thread; ReadObservation may be called from any thread.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "base/status.h"
#include "blackboard/records.h"

namespace aex::blackboard {

// Everything a store holds except the bytes of observations, each list in id order (status
// changes in seq order). Descriptors carry their posted status in both status fields.
struct StoredData {
  std::vector<Session> sessions;
  std::vector<Action> actions;
  std::vector<Entity> entities;
  std::vector<ObservationInfo> observations;
  std::vector<Descriptor> descriptors;
  std::vector<StatusChange> status_changes;
  std::vector<Decision> decisions;
};

// What one action leaves: its outcome, the entities it found, its raw data, its descriptors
// and the status changes it made. Written all or nothing.
struct ActionCommit {
  Action action;  // the finished action (state, reason, finished_at, finished_seq, ...)
  std::vector<Entity> entities;
  std::vector<Observation> observations;
  std::vector<Descriptor> descriptors;
  std::vector<StatusChange> status_changes;
};

class Store {
 public:
  virtual ~Store() = default;

  // Everything stored, for rebuilding the in-memory state at open.
  virtual Result<StoredData> Load() = 0;

  virtual Status AddSession(const Session& session) = 0;
  // Records that an action started: a crash of the process afterwards leaves it 'running'. (The
  // SQLite store records it in its lock file and writes it to the database with the action's
  // commit, which makes it durable against a power loss too; see blackboard/pending.h.)
  virtual Status StartAction(const Action& action) = 0;
  // One transaction; on error nothing of it is stored.
  virtual Status CommitAction(const ActionCommit& commit) = 0;
  // A decision of a running action is kept with the action's start, and stored with its commit.
  virtual Status AddDecision(const Decision& decision) = 0;

  // The bytes of an observation. NotFound when there is none with that id.
  virtual Result<Observation> ReadObservation(ObservationId id) const = 0;

  // "sqlite:/var/lib/aex/blackboard.sqlite", "memory".
  virtual std::string Describe() const = 0;
};

}  // namespace aex::blackboard
