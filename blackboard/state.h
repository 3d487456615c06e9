// State: one consistent version of everything on the blackboard. The blackboard publishes a
// new State after each commit and hands out Snapshots (shared pointers to a const State),
// which stay valid and unchanged for as long as they are held, whatever is written meanwhile.
//
// A const State is safe to read from any number of threads. The mutating methods are for
// the blackboard's writer only, on a State that has not been published.
#pragma once

#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "blackboard/persistent_vector.h"
#include "blackboard/records.h"

namespace aex::blackboard {

class State {
 public:
  // The last change in this version; 0 for an empty blackboard.
  Seq last_seq() const { return last_seq_; }

  // Lookups return nullptr when the id does not exist in this version.
  const Session* session(SessionId id) const;
  const Entity* entity(EntityId id) const;
  const Descriptor* descriptor(DescriptorId id) const;
  const Action* action(ActionId id) const;
  const ObservationInfo* observation(ObservationId id) const;
  const Decision* decision(DecisionId id) const;

  size_t session_count() const { return sessions_.size(); }
  size_t entity_count() const { return entities_.size(); }
  size_t descriptor_count() const { return descriptors_.size(); }
  size_t action_count() const { return actions_.size(); }
  size_t observation_count() const { return observations_.size(); }
  size_t decision_count() const { return decisions_.size(); }

  // The children of `parent` in creation order; only those of `kind` when given.
  // A parent of 0 lists the workspaces.
  std::vector<EntityId> Children(EntityId parent,
                                 std::optional<EntityKind> kind = std::nullopt) const;
  // Every entity of `kind`, in creation order.
  std::vector<EntityId> EntitiesOfKind(EntityKind kind) const;
  // The nearest entity of `kind` among `id` and its ancestors; nullptr when there is none.
  const Entity* AncestorOfKind(EntityId id, EntityKind kind) const;

  // The newest descriptor named `name` on `entity` that holds now (hypothesized or
  // verified); nullptr when there is none.
  const Descriptor* Current(EntityId entity, const std::string& name) const;
  // The descriptors on `entity` in posting order: those that hold now, or all of them.
  std::vector<const Descriptor*> Descriptors(EntityId entity, bool live_only = true) const;
  // Every estimate of `name` on `entity`, oldest first, whatever its status.
  std::vector<const Descriptor*> History(EntityId entity, const std::string& name) const;
  // The status changes of a descriptor, oldest first.
  std::vector<StatusChange> StatusHistory(DescriptorId id) const;

  // The observations stored with an action.
  std::vector<ObservationId> ObservationsOf(ActionId action) const;
  // The descriptors an action posted.
  std::vector<DescriptorId> DescriptorsOf(ActionId action) const;

  // Events with seq > `after`, oldest first, at most `max`.
  std::vector<Event> EventsSince(Seq after, size_t max = SIZE_MAX) const;
  size_t event_count() const { return events_.size(); }

  // --- Writer side. Ids must come in order: the next id is count + 1. ---
  void AddSession(Session s);
  void AddEntity(Entity e);
  void AddAction(Action a);
  void UpdateAction(Action a);
  void AddObservation(ObservationInfo o);
  void AddDescriptor(Descriptor d);
  void ChangeStatus(const StatusChange& change);
  void AddDecision(Decision d);
  void AddEvent(const Event& e);

 private:
  struct EntityIndex {
    PersistentVector<DescriptorId> descriptors;
    PersistentVector<EntityId> children;
  };
  struct ActionIndex {
    PersistentVector<ObservationId> observations;
    PersistentVector<DescriptorId> descriptors;
  };

  template <typename T>
  static const T* At(const PersistentVector<std::shared_ptr<T>>& v, int64_t id) {
    return (id >= 1 && static_cast<size_t>(id) <= v.size()) ? v[id - 1].get() : nullptr;
  }
  // The element at `i` for writing: copied first unless this State is its only holder, so
  // that published versions never change and repeated writes to one element within one
  // commit copy it once.
  template <typename T>
  static T& Writable(PersistentVector<std::shared_ptr<T>>& v, size_t i) {
    std::shared_ptr<T>& slot = v.mutable_at(i);
    if (slot.use_count() > 1) slot = std::make_shared<T>(*slot);
    return *slot;
  }
  void Touch(Seq seq) { last_seq_ = std::max(last_seq_, seq); }

  PersistentVector<std::shared_ptr<const Session>> sessions_;
  PersistentVector<std::shared_ptr<const Entity>> entities_;
  PersistentVector<std::shared_ptr<EntityIndex>> entity_index_;
  PersistentVector<EntityId> workspaces_;
  PersistentVector<std::shared_ptr<const Descriptor>> descriptors_;
  PersistentVector<std::shared_ptr<const Action>> actions_;
  PersistentVector<std::shared_ptr<ActionIndex>> action_index_;
  PersistentVector<std::shared_ptr<const ObservationInfo>> observations_;
  PersistentVector<std::shared_ptr<const Decision>> decisions_;
  PersistentVector<StatusChange> status_changes_;
  PersistentVector<Event> events_;
  Seq last_seq_ = 0;
};

using Snapshot = std::shared_ptr<const State>;

}  // namespace aex::blackboard
