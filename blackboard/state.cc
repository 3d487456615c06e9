#include "blackboard/state.h"

#include <algorithm>
#include <cassert>

namespace aex::blackboard {

const char* Name(EventKind kind) {
  switch (kind) {
    case EventKind::kSessionStarted:
      return "session_started";
    case EventKind::kActionStarted:
      return "action_started";
    case EventKind::kActionFinished:
      return "action_finished";
    case EventKind::kEntityCreated:
      return "entity_created";
    case EventKind::kObservationStored:
      return "observation_stored";
    case EventKind::kDescriptorPosted:
      return "descriptor_posted";
    case EventKind::kStatusChanged:
      return "status_changed";
    case EventKind::kDecisionRecorded:
      return "decision_recorded";
  }
  return "?";
}

const Session* State::session(SessionId id) const { return At(sessions_, id); }
const Entity* State::entity(EntityId id) const { return At(entities_, id); }
const Descriptor* State::descriptor(DescriptorId id) const { return At(descriptors_, id); }
const Action* State::action(ActionId id) const { return At(actions_, id); }
const ObservationInfo* State::observation(ObservationId id) const { return At(observations_, id); }
const Decision* State::decision(DecisionId id) const { return At(decisions_, id); }

std::vector<EntityId> State::Children(EntityId parent, std::optional<EntityKind> kind) const {
  std::vector<EntityId> out;
  auto keep = [&](EntityId id) {
    if (!kind || entity(id)->kind == *kind) out.push_back(id);
  };
  if (parent == 0) {
    for (size_t i = 0; i < workspaces_.size(); ++i) keep(workspaces_[i]);
    return out;
  }
  if (entity(parent) == nullptr) return out;
  const EntityIndex& index = *entity_index_[parent - 1];
  for (size_t i = 0; i < index.children.size(); ++i) keep(index.children[i]);
  return out;
}

std::vector<EntityId> State::EntitiesOfKind(EntityKind kind) const {
  std::vector<EntityId> out;
  for (size_t i = 0; i < entities_.size(); ++i) {
    if (entities_[i]->kind == kind) out.push_back(entities_[i]->id);
  }
  return out;
}

const Entity* State::AncestorOfKind(EntityId id, EntityKind kind) const {
  for (const Entity* e = entity(id); e != nullptr; e = entity(e->parent)) {
    if (e->kind == kind) return e;
  }
  return nullptr;
}

const Descriptor* State::Current(EntityId entity_id, const std::string& name) const {
  if (entity(entity_id) == nullptr) return nullptr;
  const EntityIndex& index = *entity_index_[entity_id - 1];
  for (size_t i = index.descriptors.size(); i-- > 0;) {
    const Descriptor* d = descriptor(index.descriptors[i]);
    if (d->name == name && IsLive(d->status)) return d;
  }
  return nullptr;
}

std::vector<const Descriptor*> State::Descriptors(EntityId entity_id, bool live_only) const {
  std::vector<const Descriptor*> out;
  if (entity(entity_id) == nullptr) return out;
  const EntityIndex& index = *entity_index_[entity_id - 1];
  for (size_t i = 0; i < index.descriptors.size(); ++i) {
    const Descriptor* d = descriptor(index.descriptors[i]);
    if (!live_only || IsLive(d->status)) out.push_back(d);
  }
  return out;
}

std::vector<const Descriptor*> State::History(EntityId entity_id, const std::string& name) const {
  std::vector<const Descriptor*> out;
  for (const Descriptor* d : Descriptors(entity_id, /*live_only=*/false)) {
    if (d->name == name) out.push_back(d);
  }
  return out;
}

std::vector<StatusChange> State::StatusHistory(DescriptorId id) const {
  std::vector<StatusChange> out;
  for (size_t i = 0; i < status_changes_.size(); ++i) {
    if (status_changes_[i].descriptor == id) out.push_back(status_changes_[i]);
  }
  return out;
}

namespace {
template <typename T>
std::vector<T> ToVector(const PersistentVector<T>& v) {
  std::vector<T> out;
  out.reserve(v.size());
  for (size_t i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}
}  // namespace

std::vector<ObservationId> State::ObservationsOf(ActionId id) const {
  if (action(id) == nullptr) return {};
  return ToVector(action_index_[id - 1]->observations);
}

std::vector<DescriptorId> State::DescriptorsOf(ActionId id) const {
  if (action(id) == nullptr) return {};
  return ToVector(action_index_[id - 1]->descriptors);
}

std::vector<Event> State::EventsSince(Seq after, size_t max) const {
  // Events are in seq order: binary search for the first one after `after`.
  size_t lo = 0, hi = events_.size();
  while (lo < hi) {
    const size_t mid = (lo + hi) / 2;
    if (events_[mid].seq <= after)
      lo = mid + 1;
    else
      hi = mid;
  }
  std::vector<Event> out;
  for (size_t i = lo; i < events_.size() && out.size() < max; ++i) out.push_back(events_[i]);
  return out;
}

void State::AddSession(Session s) {
  assert(s.id == static_cast<SessionId>(sessions_.size()) + 1);
  Touch(s.seq);
  sessions_.push_back(std::make_shared<const Session>(std::move(s)));
}

void State::AddEntity(Entity e) {
  assert(e.id == static_cast<EntityId>(entities_.size()) + 1);
  Touch(e.seq);
  if (e.parent == 0) {
    workspaces_.push_back(e.id);
  } else {
    Writable(entity_index_, e.parent - 1).children.push_back(e.id);
  }
  entities_.push_back(std::make_shared<const Entity>(std::move(e)));
  entity_index_.push_back(std::make_shared<EntityIndex>());
}

void State::AddAction(Action a) {
  assert(a.id == static_cast<ActionId>(actions_.size()) + 1);
  Touch(std::max(a.seq, a.finished_seq));
  actions_.push_back(std::make_shared<const Action>(std::move(a)));
  action_index_.push_back(std::make_shared<ActionIndex>());
}

void State::UpdateAction(Action a) {
  assert(action(a.id) != nullptr);
  Touch(std::max(a.seq, a.finished_seq));
  const ActionId id = a.id;
  actions_.set(id - 1, std::make_shared<const Action>(std::move(a)));
}

void State::AddObservation(ObservationInfo o) {
  assert(o.id == static_cast<ObservationId>(observations_.size()) + 1);
  Touch(o.seq);
  Writable(action_index_, o.action - 1).observations.push_back(o.id);
  observations_.push_back(std::make_shared<const ObservationInfo>(std::move(o)));
}

void State::AddDescriptor(Descriptor d) {
  assert(d.id == static_cast<DescriptorId>(descriptors_.size()) + 1);
  Touch(d.seq);
  Writable(entity_index_, d.entity - 1).descriptors.push_back(d.id);
  if (action(d.provenance.action) != nullptr) {
    Writable(action_index_, d.provenance.action - 1).descriptors.push_back(d.id);
  }
  descriptors_.push_back(std::make_shared<const Descriptor>(std::move(d)));
}

void State::ChangeStatus(const StatusChange& change) {
  const Descriptor* old = descriptor(change.descriptor);
  assert(old != nullptr);
  Touch(change.seq);
  Descriptor updated = *old;
  updated.status = change.status;
  descriptors_.set(change.descriptor - 1, std::make_shared<const Descriptor>(std::move(updated)));
  status_changes_.push_back(change);
}

void State::AddDecision(Decision d) {
  assert(d.id == static_cast<DecisionId>(decisions_.size()) + 1);
  Touch(d.seq);
  decisions_.push_back(std::make_shared<const Decision>(std::move(d)));
}

void State::AddEvent(const Event& e) {
  assert(events_.empty() || events_.back().seq < e.seq);
  Touch(e.seq);
  events_.push_back(e);
}

}  // namespace aex::blackboard
