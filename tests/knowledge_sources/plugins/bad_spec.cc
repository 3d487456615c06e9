// A plugin whose knowledge source names a descriptor the rules do not know.
#include "knowledge_sources/knowledge_source.h"

namespace {
class Colour final : public aex::knowledge_sources::KnowledgeSource {
 public:
  const aex::knowledge_sources::Spec& spec() const override { return spec_; }
  std::vector<aex::blackboard::EntityId> Targets(const aex::blackboard::State&) const override {
    return {};
  }
  void Run(aex::blackboard::EntityId, const aex::blackboard::State&,
           const aex::knowledge_sources::Devices&, aex::blackboard::ActionBatch* batch) override {
    batch->Fail(aex::blackboard::FailureKind::kNoResult, "never runs");
  }

 private:
  aex::knowledge_sources::Spec spec_{"vision.colour", "vision", {}, {"surface.colour"}};
};
void Fill(aex::knowledge_sources::KnowledgeSourceList* list) {
  list->push_back(std::make_unique<Colour>());
}
}  // namespace

AEX_DEFINE_PLUGIN(Fill)
