#include "knowledge_sources/common/post_objects.h"

#include <nlohmann/json.hpp>
#include <string>

namespace aex::knowledge_sources {

std::optional<geometry::Box3> WorkspaceBounds(const blackboard::State& state,
                                              blackboard::EntityId entity) {
  const blackboard::Entity* ws = state.AncestorOfKind(entity, blackboard::EntityKind::kWorkspace);
  if (ws == nullptr) return std::nullopt;
  const blackboard::Descriptor* b = state.Current(ws->id, "workspace.bounds");
  if (b == nullptr) return std::nullopt;
  return std::get<geometry::Box3>(b->value);
}

double TableZ(const blackboard::State& state, blackboard::EntityId entity) {
  const std::optional<geometry::Box3> bounds = WorkspaceBounds(state, entity);
  return bounds ? bounds->min().z() : 0.0;
}

bool ReadObject(const blackboard::State& state, blackboard::EntityId object,
                blackboard::ActionBatch* batch, geometry::Vec3* position, geometry::Box3* box) {
  const blackboard::Descriptor* p = state.Current(object, "object.position");
  const blackboard::Descriptor* b = state.Current(object, "object.bbox");
  if (p == nullptr || b == nullptr) {
    batch->Fail(blackboard::FailureKind::kTargetGone,
                "target vanished: the object has no position or box any more");
    return false;
  }
  *position = std::get<geometry::Vec3>(p->value);
  *box = std::get<geometry::Box3>(b->value);
  return true;
}

void PostFoundObjects(blackboard::EntityId workspace, const std::vector<FoundEntity>& found,
                      const std::vector<double>& position_covariance, double count_confidence,
                      blackboard::ActionBatch* batch) {
  using namespace aex::blackboard;
  PostOptions count;
  count.uncertainty.confidence = count_confidence;
  batch->PostDescriptor(workspace, "workspace.object_count", static_cast<int64_t>(found.size()),
                        count);
  nlohmann::json relative = nlohmann::json::array();
  for (size_t i = 0; i < found.size(); ++i) {
    EntityRef object =
        batch->NewEntity(EntityKind::kObject, workspace, "o" + std::to_string(i + 1));
    PostOptions position;
    position.uncertainty.covariance = position_covariance;
    batch->PostDescriptor(object, "object.position", found[i].position, position);
    batch->PostDescriptor(object, "object.bbox", found[i].bbox);
    for (size_t j = i + 1; j < found.size(); ++j) {
      const geometry::Vec3 d = found[j].position - found[i].position;
      relative.push_back({{"from", i + 1}, {"to", j + 1}, {"offset", {d.x(), d.y(), d.z()}}});
    }
  }
  batch->PostDescriptor(workspace, "workspace.relative_positions", JsonText{relative.dump()});
}

}  // namespace aex::knowledge_sources
