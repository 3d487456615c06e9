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
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "blackboard/state.h"
#include "scheduler/rules.h"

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
  // It settles what an earlier action found (the data integration, offered when an object's
  // evidence changed): rated whatever its products, and run before anything is chosen, in
  // every mode (see Controller::Decide).
  bool settles = false;
  // What the knowledge source expects of a product now (a calibration measured it), in place
  // of rules/costs.json's accuracy: descriptor -> (expected error, or none for the rules'
  // figure; why).
  struct Expected {
    std::optional<double> error;
    std::string why;
  };
  std::map<std::string, Expected> expected = {};
  // Why the knowledge source offers this target now (KnowledgeSource::Why), or empty.
  std::string why = {};
};

// The operator's standing overrides.
struct Control {
  std::set<std::string> disabled_sources;
  std::set<std::string> banned_sensors;
  std::map<std::string, double> sensor_preference;  // multiplies the rating: < 1 prefers
  // Replaces a rule's factor, by rule name; for a rule that excludes, lifts the exclusion.
  std::map<std::string, double> rule_weight;
};

struct Contribution {
  std::string source;  // "cost", "reliability", "complexity", "rule:<name>", "operator", "why"
  std::string detail;
  double value = 0;  // additive for cost/complexity, a factor otherwise
};

struct Activation {
  std::string knowledge_source;
  std::string sensor;
  blackboard::EntityId target = 0;
  std::string descriptor;  // the missing product its rating is for
  double rating = 0;
  bool settles = false;  // as its candidate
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
