// Human-readable text of what a blackboard holds: the entity tree with the descriptors that
// hold now (value, status, provenance), then the actions with their outcomes.
#pragma once

#include <string>

#include "blackboard/state.h"

namespace aex::daemon {

std::string DescribeBlackboard(const blackboard::State& state);

}  // namespace aex::daemon
