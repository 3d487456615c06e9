#include "knowledge_sources/integration/pose_doubt.h"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace aex::knowledge_sources::integration {

using namespace aex::blackboard;

namespace {

// The newest action that confirmed where the object is, or raised a doubt about it.
ActionId Confirmed(const State& state, EntityId object) {
  ActionId last = 0;
  const std::vector<const Descriptor*> seen = state.History(object, "object.position");
  if (!seen.empty()) last = seen.front()->provenance.action;
  for (const char* name : {"object.pose_check", "object.pose_doubt"}) {
    for (const Descriptor* d : state.History(object, name))
      last = std::max(last, d->provenance.action);
  }
  return last;
}

// A contact that failed finding nothing where it pressed ("no contact: ...").
bool FoundNothing(const Action& a) {
  return a.state == ActionState::kFailed && a.failure == FailureKind::kNoReading &&
         a.reason.rfind("no contact", 0) == 0;
}

}  // namespace

std::vector<ActionId> ContactsSinceConfirmed(const State& state, EntityId object) {
  std::vector<ActionId> out;
  for (size_t id = Confirmed(state, object) + 1; id <= state.action_count(); ++id) {
    const Action* a = state.action(static_cast<ActionId>(id));
    if (a == nullptr || (a->sensor != "force" && a->sensor != "tactile")) continue;
    const Entity* owner = state.AncestorOfKind(a->target, EntityKind::kObject);
    if (owner != nullptr && owner->id == object) out.push_back(a->id);
  }
  return out;
}

bool NoContactSince(const State& state, EntityId object, Seq seq) {
  for (ActionId id : ContactsSinceConfirmed(state, object)) {
    const Action* a = state.action(id);
    if (a->finished_seq > seq && FoundNothing(*a)) return true;
  }
  return false;
}

bool PostPoseDoubt(const State& state, EntityId object, std::vector<Contradiction> found,
                   ActionBatch* batch) {
  const std::vector<ActionId> contacts = ContactsSinceConfirmed(state, object);
  if (contacts.empty()) return false;
  // No contact where the model has the object.
  for (ActionId id : contacts) {
    const Action* a = state.action(id);
    if (FoundNothing(*a)) found.push_back({a->knowledge_source + " found " + a->reason, 0});
  }
  if (found.empty()) return false;
  const Contradiction& worst = *std::max_element(
      found.begin(), found.end(),
      [](const Contradiction& a, const Contradiction& b) { return a.by_m < b.by_m; });
  const nlohmann::json doubt = {
      {"detected", worst.what}, {"by_m", worst.by_m}, {"contacts", contacts}};
  batch->PostDescriptor(object, "object.pose_doubt", JsonText{doubt.dump()},
                        PostOptions::WithStatus(DescriptorStatus::kHypothesized));
  if (const Descriptor* check = state.Current(object, "object.pose_check")) {
    batch->ChangeStatus(check->id, DescriptorStatus::kSuperseded,
                        "in doubt again after a contact: " + worst.what);
  }
  return true;
}

}  // namespace aex::knowledge_sources::integration
