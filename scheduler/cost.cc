#include "scheduler/cost.h"

#include <algorithm>
#include <functional>

namespace aex::scheduler {

namespace {

bool Usable(const CostQuery& q, const std::string& sensor) {
  return q.usable.empty() || q.usable.count(sensor) > 0;
}

// The cheapest usable sensor for one descriptor, its own dependencies aside.
std::optional<PlanStep> CheapestCell(const Rulebook& rules, const std::string& descriptor,
                                     const CostQuery& q) {
  std::optional<PlanStep> best;
  for (const SensorRule& s : rules.sensors()) {
    if (!Usable(q, s.name)) continue;
    const double c = rules.cost(descriptor, s.name);
    if (c > 0 && (!best || c < best->cost)) best = PlanStep{descriptor, s.name, c};
  }
  return best;
}

}  // namespace

std::optional<CostPlan> CostWithDependencies(const Rulebook& rules, const std::string& descriptor,
                                             const std::string& sensor, const CostQuery& query) {
  const DescriptorRule* target = rules.descriptor(descriptor);
  if (target == nullptr || !Usable(query, sensor)) return std::nullopt;
  const double own = rules.cost(descriptor, sensor);
  if (own <= 0) return std::nullopt;

  // The missing closure, dependencies first (post-order), each once.
  std::vector<std::string> missing;
  std::set<std::string> seen;
  std::function<void(const DescriptorRule&)> collect = [&](const DescriptorRule& d) {
    for (const std::string& dep : d.depends_on) {
      if (query.known.count(dep) || !seen.insert(dep).second) continue;
      collect(*rules.descriptor(dep));
      missing.push_back(dep);
    }
  };
  collect(*target);

  CostPlan plan;
  for (const std::string& m : missing) {
    std::optional<PlanStep> step = CheapestCell(rules, m, query);
    if (!step) return std::nullopt;
    plan.total += step->cost;
    plan.steps.push_back(*step);
  }
  plan.total += own;
  plan.steps.push_back(PlanStep{descriptor, sensor, own});
  return plan;
}

std::optional<CostPlan> CheapestPlan(const Rulebook& rules, const std::string& descriptor,
                                     const CostQuery& query) {
  std::optional<CostPlan> best;
  for (const SensorRule& s : rules.sensors()) {
    std::optional<CostPlan> plan = CostWithDependencies(rules, descriptor, s.name, query);
    if (plan && (!best || plan->total < best->total)) best = std::move(plan);
  }
  return best;
}

double ReferenceMatrixProductCost(const Rulebook& rules, const std::string& descriptor,
                                  const std::string& sensor) {
  const DescriptorRule* d = rules.descriptor(descriptor);
  if (d == nullptr) return 0;
  double total = rules.cost(descriptor, sensor);
  for (const std::string& dep : d->depends_on) total += rules.cost(dep, sensor);
  return total;
}

}  // namespace aex::scheduler
