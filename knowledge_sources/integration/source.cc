#include "knowledge_sources/integration/source.h"

#include <algorithm>

#include "knowledge_sources/integration/pose_doubt.h"

namespace aex::knowledge_sources::integration {

namespace {

using namespace aex::blackboard;

bool FromIntegration(const State& state, ActionId action) {
  const Action* a = state.action(action);
  return a != nullptr && a->knowledge_source == kName;
}

class IntegrationSource : public KnowledgeSource {
 public:
  explicit IntegrationSource(const Options& options) : options_(options) {
    spec_.name = kName;
    spec_.sensor = "none";
    spec_.needs = {"object.bbox", "surface.plane"};
    spec_.produces = {"object.model", "object.category", "object.verification",
                      "object.pose_doubt"};
    spec_.settles = true;
  }

  const Spec& spec() const override { return spec_; }

  std::vector<EntityId> Targets(const State& state) const override {
    std::vector<EntityId> out;
    for (EntityId o : state.EntitiesOfKind(EntityKind::kObject)) {
      const std::vector<EntityId> surfaces = state.Children(o, EntityKind::kSurface);
      const bool planes = std::any_of(surfaces.begin(), surfaces.end(), [&](EntityId s) {
        return state.Current(s, "surface.plane") != nullptr;
      });
      // A thin object has no surface of its own: its composite imprint is what is integrated
      // (the category it gives).
      const bool imprint = state.Current(o, "object.imprint") != nullptr;
      if ((planes || imprint) && EvidenceChanged(state, o)) out.push_back(o);
    }
    return out;
  }

  void Run(EntityId target, const State& state, const Devices&, ActionBatch* batch) override {
    Integrate(state, target, options_, batch);
  }

 private:
  Options options_;
  Spec spec_;
};

}  // namespace

bool EvidenceChanged(const State& state, EntityId object) {
  // The last integration of the object that succeeded.
  Seq integrated = 0;
  for (size_t id = state.action_count(); id >= 1; --id) {
    const Action* a = state.action(static_cast<ActionId>(id));
    if (a->knowledge_source == kName && a->target == object &&
        a->state == ActionState::kSucceeded) {
      integrated = a->finished_seq;
      break;
    }
  }
  // A touch that found nothing where the object should be (it posted nothing).
  if (NoContactSince(state, object, integrated)) return true;
  // Every descriptor posted or status changed since, by another action, on the object or below.
  for (const Event& e : state.EventsSince(integrated)) {
    if (e.kind != EventKind::kDescriptorPosted && e.kind != EventKind::kStatusChanged) continue;
    if (FromIntegration(state, e.action)) continue;
    const Entity* owner = state.AncestorOfKind(e.entity, EntityKind::kObject);
    if (owner != nullptr && owner->id == object) return true;
  }
  return false;
}

std::unique_ptr<KnowledgeSource> MakeIntegrationSource(const Options& options) {
  return std::make_unique<IntegrationSource>(options);
}

}  // namespace aex::knowledge_sources::integration
