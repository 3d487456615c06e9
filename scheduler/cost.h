// The cost of extracting a descriptor for a target, with whatever it still depends on.
//
// The reference multiplies the dependency matrix by the cost matrix (eqs. 3.6-3.7), which
// prices a dependency at that same sensor's cell, so a dependency the sensor cannot extract
// (a 0 cell) counts as free. Here a 0 cell means impossible, an unusable sensor drops out,
// and the cost of extracting d with s is C(d, s) plus the cheapest way of obtaining each
// descriptor that d still needs: the dependencies of d that are not yet known, and theirs in
// turn (a known descriptor needs nothing more). Each missing descriptor is obtained once, by
// its cheapest usable sensor. Because a descriptor's dependencies do not depend on the sensor
// that extracts it, this is the cheapest path through the dependency graph to d.
//
// Pure functions of their arguments; thread-safe.
#pragma once

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "scheduler/rules.h"

namespace aex::scheduler {

struct CostQuery {
  std::set<std::string> known;   // descriptors already on the blackboard for the target
  std::set<std::string> usable;  // sensors that may be used; empty means every sensor
};

struct PlanStep {
  std::string descriptor;
  std::string sensor;
  double cost = 0;
};

struct CostPlan {
  double total = 0;
  // The missing dependencies, each before what needs it, then the descriptor itself.
  std::vector<PlanStep> steps;
};

// Extracting `descriptor` with `sensor`; nullopt when it is impossible (the sensor cannot
// extract it or is not usable, or a missing dependency has no usable sensor).
std::optional<CostPlan> CostWithDependencies(const Rulebook& rules, const std::string& descriptor,
                                             const std::string& sensor, const CostQuery& query);

// The cheapest plan for `descriptor` over every usable sensor; nullopt when none exists.
std::optional<CostPlan> CheapestPlan(const Rulebook& rules, const std::string& descriptor,
                                     const CostQuery& query);

// The reference's C_Dd(d, s) = sum over r of D(d, r) C(r, s) (eq. 3.7), with D the rows of
// Table 3.4 (the descriptor itself and its listed dependencies). For comparison only.
double ReferenceMatrixProductCost(const Rulebook& rules, const std::string& descriptor,
                                  const std::string& sensor);

}  // namespace aex::scheduler
