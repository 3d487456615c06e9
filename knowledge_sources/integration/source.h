// The data integration as a knowledge source (sensor "none"): it offers every object whose
// evidence changed since the object was last integrated — a descriptor posted or a status
// changed on it or below it by any other action — once the object has a sensed plane to
// model, and settles it (Candidate::settles): the scheduler runs it before choosing anything
// else, so no front end decides when the data integration runs. Run() is Integrate()
// (integrate.h) into the action's batch.
//
// Thread-compatible, as every knowledge source: used from the exploration thread.
#pragma once

#include <memory>

#include "knowledge_sources/integration/integrate.h"
#include "knowledge_sources/knowledge_source.h"

namespace aex::knowledge_sources::integration {

// True when something other than the integration changed what `object` holds since the last
// integration of it succeeded (or ever, before the first).
bool EvidenceChanged(const blackboard::State& state, blackboard::EntityId object);

std::unique_ptr<KnowledgeSource> MakeIntegrationSource(const Options& options = {});

}  // namespace aex::knowledge_sources::integration
