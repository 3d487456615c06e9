// The rules the scheduler works with (rules/), by their names in the scheduler.
#pragma once

#include "rules/rulebook.h"
#include "rules/scheduling_policy.h"

namespace aex::scheduler {

using rules::DescriptorRule;
using rules::Extraction;
using rules::Rulebook;
using rules::RulesText;
using rules::SchedulingPolicy;
using rules::SchedulingRule;
using rules::SensorRule;

}  // namespace aex::scheduler
