// SchedulingPolicy: rules/scheduling.json read and checked — the weights of a rating beyond
// its cost, the scheduling rules (conditions on an activation that multiply its rating or
// exclude it) and the stop criteria. The scheduler rates activations with it
// (scheduler/agenda.h). An immutable value once loaded; safe to share between threads.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "base/status.h"
#include "rules/rulebook.h"

namespace aex::rules {

// A rule of rules/scheduling.json: when every condition given holds, multiply the rating (or
// exclude the activation).
struct SchedulingRule {
  std::string name;
  std::string about;
  // Conditions; empty means any.
  std::string knowledge_source;  // a name, or a prefix ending in '*' ("tactile.*")
  std::string sensor;
  std::string target_kind;  // "workspace", "object", "surface", "edge", "vertex"
  // Descriptor conditions on the target or its object: name -> required text value ("" means
  // present with any value); a name with a leading '!' must be absent.
  std::map<std::string, std::string> descriptors;
  bool hypothesis_pending = false;  // the target has a hypothesized descriptor this would check
  double multiply = 1.0;
  bool exclude = false;
};

struct SchedulingPolicy {
  double complexity_weight_per_s = 0.01;
  double accuracy_exponent = 0.5;
  std::vector<SchedulingRule> rules;
  // Stop criteria.
  int progress_window = 4;  // actions on an object that changed nothing before it is done
  // An action changed an object when it gave it a descriptor (or an entity) it did not hold,
  // changed its model's feature counts, or moved its model's volume by at least this fraction.
  double min_progress = 0.01;
  int failures_to_drop = 2;            // failures of one activation before it leaves the agenda
  int sensor_failures_to_disable = 3;  // consecutive failures before a sensor is unusable
  int max_actions = 400;
};

// Errors name the file and the rule ("rules/scheduling.json: rules[2] (thin-imprint): ...").
Result<SchedulingPolicy> ParseSchedulingPolicy(const RulesText& file, const Rulebook& rules);
Result<SchedulingPolicy> LoadSchedulingPolicy(const std::string& path, const Rulebook& rules);

}  // namespace aex::rules
