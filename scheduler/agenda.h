// The agenda: every activation (a knowledge source on a target entity) that could run now,
// rated from the rules, with the contributions behind each rating so that an operator can see
// why one comes before another.
//
// A rating is a cost (lower runs first): the cost of the cheapest descriptor the activation
// would add, with its missing dependencies (scheduler/cost.h, Tables 3.4 and 3.5), divided by
// the sensor's reliability, times (its expected error / the best sensor's for that descriptor)
// to the power `accuracy_exponent`, plus the expected time weighted by
// `complexity_weight_per_s`, then
// multiplied by every scheduling rule (rules/scheduling.json) whose condition holds and by the
// operator's preference for the sensor. An activation is left out, with the reason, when its
// knowledge source is disabled, its sensor banned or unusable, the arm cannot reach the target,
// a rule excludes it, or nothing it produces is still missing on the target.
//
// Pure functions of their arguments; thread-safe.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "blackboard/state.h"
#include "scheduler/rulebook.h"

namespace aex::scheduler {

// What a knowledge source offers for one target (the daemon asks each knowledge source).
struct Candidate {
  std::string knowledge_source;
  std::string sensor;
  blackboard::EntityId target = 0;
  std::vector<std::string> produces;
  // Non-empty: the arm cannot get the sensor to the target, and why (a precondition the daemon
  // checks before rating; the activation is left out with it).
  std::string unreachable = {};
};

// A rule of rules/scheduling.json: when every condition given holds, multiply the rating (or
// exclude the activation).
struct SchedulingRule {
  std::string name;
  std::string about;
  // Conditions; empty means any.
  std::string knowledge_source;  // a name, or a prefix ending in '*' ("tactile.*")
  std::string sensor;
  std::string target_kind;       // "workspace", "object", "surface", "edge", "vertex"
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
  int progress_window = 4;        // actions on an object that changed nothing before it is done
  // An action changed an object when it gave it a descriptor (or an entity) it did not hold,
  // changed its model's feature counts, or moved its model's volume by at least this fraction.
  double min_progress = 0.01;
  int failures_to_drop = 2;       // failures of one activation before it leaves the agenda
  int sensor_failures_to_disable = 3;  // consecutive failures before a sensor is unusable
  int max_actions = 400;
};

// Errors name the file and the rule ("rules/scheduling.json: rules[2] (thin-imprint): ...").
Result<SchedulingPolicy> ParseSchedulingPolicy(const RulesText& file, const Rulebook& rules);
Result<SchedulingPolicy> LoadSchedulingPolicy(const std::string& path, const Rulebook& rules);

// The operator's standing overrides.
struct Control {
  std::set<std::string> disabled_sources;
  std::set<std::string> banned_sensors;
  std::map<std::string, double> sensor_preference;  // multiplies the rating: < 1 prefers
  std::map<std::string, double> rule_weight;        // replaces a rule's factor, by rule name
};

struct Contribution {
  std::string source;  // "cost", "reliability", "complexity", "rule:<name>", "operator"
  std::string detail;
  double value = 0;    // additive for cost/complexity, a factor otherwise
};

struct Activation {
  std::string knowledge_source;
  std::string sensor;
  blackboard::EntityId target = 0;
  std::string descriptor;  // the missing product its rating is for
  double rating = 0;
  std::vector<Contribution> contributions;
};

struct Excluded {
  Candidate candidate;
  std::string reason;
};

struct Agenda {
  std::vector<Activation> activations;  // best (lowest rating) first
  std::vector<Excluded> excluded;
};

// `usable`: sensors that may be used now ("none" always may).
Agenda RateCandidates(const Rulebook& rules, const SchedulingPolicy& policy, const Control& control,
                      const std::set<std::string>& usable, const blackboard::State& state,
                      const std::vector<Candidate>& candidates);

// The known descriptors that count for a target: its own and its ancestors'.
std::set<std::string> KnownFor(const blackboard::State& state, blackboard::EntityId target);

}  // namespace aex::scheduler
