// An activation as JSON, as decisions store it in their explanation and the service shows it:
// {"knowledge_source", "sensor", "target", "descriptor", "rating", "contributions": [{"source",
// "detail", "value"}]}. Pure function; thread-safe.
#pragma once

#include <nlohmann/json.hpp>

#include "scheduler/agenda.h"

namespace aex::scheduler {

nlohmann::json ActivationJson(const Activation& a);

}  // namespace aex::scheduler
