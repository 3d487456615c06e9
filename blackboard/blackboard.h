// Blackboard: the system's memory. It holds the workspace -> object -> surface -> edge /
// vertex hierarchy, every descriptor any knowledge source extracted (with provenance, status,
// uncertainty and time), every action with its raw observations and outcome, and every
// scheduling decision. Each change gets the next sequence number and appears as an event.
//
// Writes go through the Store before they reach memory, one transaction per action: after a
// crash, every committed action is whole and the one that was running is marked
// interrupted when the blackboard is opened again. Nothing is overwritten: a new estimate
// supersedes the old one, and a status change is a record of its own.
//
// Thread-safe. Writes are serialized (one exploration thread writes; others may too, they
// wait). snapshot() never waits for a write in progress: it returns the last committed
// version, which stays unchanged for as long as it is held.
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "base/status.h"
#include "blackboard/action_batch.h"
#include "blackboard/registry.h"
#include "blackboard/sqlite_store.h"
#include "blackboard/state.h"
#include "blackboard/store.h"

namespace aex::blackboard {

struct BlackboardOptions {
  // The descriptor names accepted; the rules may add to the built-in eleven.
  DescriptorRegistry registry = DescriptorRegistry::Builtin();
  // Wall clock in Unix seconds; the system clock when empty. Tests inject their own.
  std::function<double()> wall_clock;
};

struct ActionStart {
  SessionId session = 0;
  std::string knowledge_source;  // "vision.localize_objects"
  std::string sensor;            // "vision", ..., or "none"
  EntityId target = 0;           // 0: no target entity
};

class Blackboard {
 public:
  // Opens (or creates) the SQLite blackboard at `path` and rebuilds its state.
  static Result<std::unique_ptr<Blackboard>> OpenFile(const std::string& path,
                                                      BlackboardOptions options = {},
                                                      const SqliteOptions& sqlite = {});
  // A blackboard on any store; loads what the store holds. Any action the store has as
  // running is marked interrupted.
  static Result<std::unique_ptr<Blackboard>> Open(std::unique_ptr<Store> store,
                                                  BlackboardOptions options = {});
  // A blackboard in memory only.
  static std::unique_ptr<Blackboard> OpenInMemory(BlackboardOptions options = {});

  Blackboard(const Blackboard&) = delete;
  Blackboard& operator=(const Blackboard&) = delete;
  ~Blackboard();

  // The last committed version. Cheap; never blocks on a writer.
  Snapshot snapshot() const;

  const DescriptorRegistry& registry() const { return options_.registry; }
  const Store& store() const { return *store_; }
  // The actions found running when the blackboard was opened, now interrupted.
  const std::vector<ActionId>& interrupted_at_open() const { return interrupted_; }

  Result<SessionId> StartSession(const std::string& name, const std::string& config_json = "{}");

  // Records that an action started; durable before it returns. Errors: an unknown session or
  // target, an empty knowledge source or sensor name.
  Result<ActionId> BeginAction(const ActionStart& start);

  // Finishes a running action with everything it found, in one transaction. The batch is
  // checked first (see ActionBatch; descriptors must be registered, on an entity of their
  // level, of their value type, superseding a live estimate of the same entity and name);
  // on any error nothing is written, the action stays running, and the caller may fix the
  // batch or commit a failure instead.
  Result<CommitReceipt> Commit(ActionId action, ActionBatch batch);

  // Records a scheduling decision (its id, seq and time are assigned here).
  Result<DecisionId> RecordDecision(Decision decision);

  // The bytes of an observation. NotFound for an unknown id.
  Result<Observation> ReadObservation(ObservationId id) const {
    return store_->ReadObservation(id);
  }

 private:
  Blackboard(std::unique_ptr<Store> store, BlackboardOptions options);
  Status Rebuild(const StoredData& data);
  Status InterruptRunning();
  double Now() const;
  Status Validate(const State& state, const Action& action, const ActionBatch& batch) const;
  void Publish(std::shared_ptr<State> next);
  // Copies the published state for a writer to change.
  std::shared_ptr<State> WorkingCopy() const;

  BlackboardOptions options_;
  std::unique_ptr<Store> store_;
  std::vector<ActionId> interrupted_;

  std::mutex write_mu_;                 // serializes writers; held across store writes
  mutable std::mutex state_mu_;         // guards state_ only, held for pointer copies
  std::shared_ptr<const State> state_;  // guarded by state_mu_
};

}  // namespace aex::blackboard
