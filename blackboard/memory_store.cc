#include "blackboard/memory_store.h"

namespace aex::blackboard {

Result<StoredData> MemoryStore::Load() {
  std::lock_guard<std::mutex> lock(mu_);
  return data_;
}

void MemoryStore::FailNextWrites(int count, Status error) {
  std::lock_guard<std::mutex> lock(mu_);
  failures_left_ = count;
  failure_ = std::move(error);
}

Status MemoryStore::TakeFailure() {
  if (failures_left_ <= 0) return Status::Ok();
  --failures_left_;
  return failure_;
}

Status MemoryStore::AddSession(const Session& session) {
  std::lock_guard<std::mutex> lock(mu_);
  AEX_RETURN_IF_ERROR(TakeFailure());
  data_.sessions.push_back(session);
  return Status::Ok();
}

Status MemoryStore::StartAction(const Action& action) {
  std::lock_guard<std::mutex> lock(mu_);
  AEX_RETURN_IF_ERROR(TakeFailure());
  data_.actions.push_back(action);
  return Status::Ok();
}

Status MemoryStore::CommitAction(const ActionCommit& commit) {
  std::lock_guard<std::mutex> lock(mu_);
  AEX_RETURN_IF_ERROR(TakeFailure());
  const ActionId id = commit.action.id;
  if (id < 1 || static_cast<size_t>(id) > data_.actions.size()) {
    return NotFound("action " + std::to_string(id) + " was never started");
  }
  data_.actions[id - 1] = commit.action;
  data_.entities.insert(data_.entities.end(), commit.entities.begin(), commit.entities.end());
  for (const Observation& o : commit.observations) {
    data_.observations.push_back(o.info);
    bytes_.push_back(o.data);
  }
  data_.descriptors.insert(data_.descriptors.end(), commit.descriptors.begin(),
                           commit.descriptors.end());
  data_.status_changes.insert(data_.status_changes.end(), commit.status_changes.begin(),
                              commit.status_changes.end());
  return Status::Ok();
}

Status MemoryStore::AddDecision(const Decision& decision) {
  std::lock_guard<std::mutex> lock(mu_);
  AEX_RETURN_IF_ERROR(TakeFailure());
  data_.decisions.push_back(decision);
  return Status::Ok();
}

Result<Observation> MemoryStore::ReadObservation(ObservationId id) const {
  std::lock_guard<std::mutex> lock(mu_);
  if (id < 1 || static_cast<size_t>(id) > data_.observations.size()) {
    return NotFound("observation " + std::to_string(id) + " does not exist");
  }
  return Observation{data_.observations[id - 1], bytes_[id - 1]};
}

}  // namespace aex::blackboard
