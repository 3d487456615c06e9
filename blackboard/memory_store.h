// MemoryStore: a Store that keeps everything in memory, for tests and scratch work. It can be
// told to refuse the next writes, to test how the blackboard handles a failing store.
//
// Thread-safe.
#pragma once

#include <mutex>

#include "blackboard/store.h"

namespace aex::blackboard {

class MemoryStore final : public Store {
 public:
  MemoryStore() = default;

  Result<StoredData> Load() override;
  Status AddSession(const Session& session) override;
  Status StartAction(const Action& action) override;
  Status CommitAction(const ActionCommit& commit) override;
  Status AddDecision(const Decision& decision) override;
  Result<Observation> ReadObservation(ObservationId id) const override;
  std::string Describe() const override { return "memory"; }

  // The next `count` writes fail with `error` (and store nothing).
  void FailNextWrites(int count, Status error);

 private:
  Status TakeFailure();

  mutable std::mutex mu_;
  StoredData data_;                          // guarded by mu_
  std::vector<std::vector<uint8_t>> bytes_;  // observation bytes by id - 1; guarded by mu_
  int failures_left_ = 0;                    // guarded by mu_
  Status failure_;                           // guarded by mu_
};

}  // namespace aex::blackboard
