#include "scheduler/agenda.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "scheduler/cost.h"

namespace aex::scheduler {

using blackboard::Descriptor;
using blackboard::EntityId;
using blackboard::State;

namespace {

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

bool NameMatches(const std::string& pattern, const std::string& name) {
  if (pattern.empty()) return true;
  if (pattern.back() == '*') return name.rfind(pattern.substr(0, pattern.size() - 1), 0) == 0;
  return pattern == name;
}

// The descriptor on the target, or on its nearest ancestor that has it.
const Descriptor* Lookup(const State& state, EntityId target, const std::string& name) {
  for (const blackboard::Entity* e = state.entity(target); e != nullptr;
       e = state.entity(e->parent)) {
    if (const Descriptor* d = state.Current(e->id, name)) return d;
    if (e->parent == 0) break;
  }
  return nullptr;
}

std::string TextOf(const Descriptor& d) {
  if (const auto* s = std::get_if<std::string>(&d.value)) return *s;
  return "";
}

bool RuleHolds(const SchedulingRule& rule, const State& state, const Candidate& c) {
  if (!NameMatches(rule.knowledge_source, c.knowledge_source)) return false;
  if (!rule.sensor.empty() && rule.sensor != c.sensor) return false;
  const blackboard::Entity* target = state.entity(c.target);
  if (!rule.target_kind.empty() &&
      (target == nullptr || blackboard::Name(target->kind) != rule.target_kind)) {
    return false;
  }
  for (const auto& [name, value] : rule.descriptors) {
    if (!name.empty() && name[0] == '!') {
      if (Lookup(state, c.target, name.substr(1)) != nullptr) return false;
      continue;
    }
    const Descriptor* d = Lookup(state, c.target, name);
    if (d == nullptr || (!value.empty() && TextOf(*d) != value)) return false;
  }
  if (rule.hypothesis_pending) {
    bool pending = false;
    for (const std::string& p : c.produces) {
      const Descriptor* d = state.Current(c.target, p);
      pending =
          pending || (d != nullptr && d->status == blackboard::DescriptorStatus::kHypothesized);
    }
    if (!pending) return false;
  }
  return true;
}

}  // namespace

std::set<std::string> KnownFor(const State& state, EntityId target) {
  std::set<std::string> known;
  for (const blackboard::Entity* e = state.entity(target); e != nullptr;
       e = state.entity(e->parent)) {
    for (const Descriptor* d : state.Descriptors(e->id)) known.insert(d->name);
    if (e->parent == 0) break;
  }
  return known;
}

Agenda RateCandidates(const Rulebook& rules, const SchedulingPolicy& policy, const Control& control,
                      const std::set<std::string>& usable, const State& state,
                      const std::vector<Candidate>& candidates) {
  Agenda agenda;
  for (const Candidate& c : candidates) {
    auto exclude = [&](std::string why) { agenda.excluded.push_back({c, std::move(why)}); };
    if (control.disabled_sources.count(c.knowledge_source)) {
      exclude("the operator disabled " + c.knowledge_source);
      continue;
    }
    if (c.sensor != "none" && control.banned_sensors.count(c.sensor)) {
      exclude("the operator banned sensor " + c.sensor);
      continue;
    }
    if (c.sensor != "none" && !usable.count(c.sensor)) {
      exclude("sensor " + c.sensor + " is not usable");
      continue;
    }
    if (!c.unreachable.empty()) {
      exclude("out of the arm's reach: " + c.unreachable);
      continue;
    }
    const blackboard::Entity* target = state.entity(c.target);
    if (c.target != 0 && target == nullptr) {
      exclude("the target is gone");
      continue;
    }
    // The cheapest product still missing (or only hypothesized) on the target, with what it
    // still depends on; a product for new entities below the target always counts.
    const std::set<std::string> known = KnownFor(state, c.target);
    CostQuery query;
    query.known = known;
    query.usable = usable;
    query.usable.insert(c.sensor);
    std::optional<CostPlan> best;
    std::string best_descriptor;
    for (const std::string& p : c.produces) {
      const DescriptorRule* rule = rules.descriptor(p);
      if (rule == nullptr) continue;
      const bool own_level = target != nullptr && rule->level == target->kind;
      const Descriptor* have = own_level ? state.Current(c.target, p) : nullptr;
      if (!c.settles) {
        if (have != nullptr && have->status != blackboard::DescriptorStatus::kHypothesized)
          continue;
        if (have != nullptr && c.sensor == have->provenance.sensor) continue;  // it made that one
      }
      CostQuery q = query;
      q.known.erase(p);
      std::optional<CostPlan> plan;
      if (c.sensor == "none") {
        plan = CostPlan{0.5, {{p, "none", 0.5}}};  // reasoning on what is known: cheap
      } else {
        plan = CostWithDependencies(rules, p, c.sensor, q);
      }
      if (plan && (!best || plan->total < best->total)) {
        best = plan;
        best_descriptor = p;
      }
    }
    if (!best) {
      exclude("nothing it produces is missing on the target");
      continue;
    }
    Activation a;
    a.knowledge_source = c.knowledge_source;
    a.sensor = c.sensor;
    a.target = c.target;
    a.descriptor = best_descriptor;
    a.settles = c.settles;
    double rating = best->total;
    std::string plan_text;
    for (const PlanStep& s : best->steps)
      plan_text += (plan_text.empty() ? "" : ", ") + s.descriptor + "/" + s.sensor;
    a.contributions.push_back(
        {"cost",
         "C(" + best_descriptor + ", " + c.sensor + ") with missing dependencies: " + plan_text,
         best->total});
    if (!c.why.empty()) a.contributions.push_back({"why", c.why, 1.0});
    if (const Extraction* e = rules.extraction(best_descriptor, c.sensor)) {
      a.contributions.push_back(
          {"reliability", "divided by the chance one attempt succeeds", 1.0 / e->reliability});
      rating /= e->reliability;
      // The error expected of this sensor (what the cell measured, where the knowledge source
      // knows it), against the least any sensor's rules give for this descriptor.
      double error = e->accuracy;
      std::string why;
      if (auto x = c.expected.find(best_descriptor); x != c.expected.end()) {
        if (x->second.error) error = *x->second.error;
        why = " (" + (x->second.error ? std::string("measured: ") : "rules/costs.json's: ") +
              x->second.why + ")";
      }
      double best_error = error;
      for (const Extraction& x : rules.extractions()) {
        if (x.descriptor == best_descriptor && x.cost > 0 && x.accuracy > 0)
          best_error = std::min(best_error, x.accuracy);
      }
      if (policy.accuracy_exponent > 0 && error > 0 && best_error > 0 &&
          (error > best_error || !why.empty())) {
        const double f = std::pow(error / best_error, policy.accuracy_exponent);
        a.contributions.push_back({"accuracy",
                                   "expected error " + Number(error) + why +
                                       " against the best sensor's " + Number(best_error) +
                                       ", to the power " + Number(policy.accuracy_exponent),
                                   f});
        rating *= f;
      }
      const double t = policy.complexity_weight_per_s * e->complexity_s;
      a.contributions.push_back({"complexity",
                                 Number(e->complexity_s) + " s expected, weighted " +
                                     Number(policy.complexity_weight_per_s) + " per s",
                                 t});
      rating += t;
    }
    bool excluded = false;
    for (const SchedulingRule& r : policy.rules) {
      if (!RuleHolds(r, state, c)) continue;
      // An operator's weight for an excluding rule lifts the exclusion (the weight applies).
      if (r.exclude && !control.rule_weight.count(r.name)) {
        exclude("rule " + r.name + " excludes it: " + r.about);
        excluded = true;
        break;
      }
      auto w = control.rule_weight.find(r.name);
      const double factor = w != control.rule_weight.end() ? w->second : r.multiply;
      rating *= factor;
      a.contributions.push_back({"rule:" + r.name, r.about, factor});
    }
    if (excluded) continue;
    auto pref = control.sensor_preference.find(c.sensor);
    if (pref != control.sensor_preference.end()) {
      rating *= pref->second;
      a.contributions.push_back({"operator", "preference for sensor " + c.sensor, pref->second});
    }
    a.rating = rating;
    agenda.activations.push_back(std::move(a));
  }
  std::stable_sort(agenda.activations.begin(), agenda.activations.end(),
                   [](const Activation& x, const Activation& y) {
                     if (x.rating != y.rating) return x.rating < y.rating;
                     return x.target < y.target;
                   });
  return agenda;
}

}  // namespace aex::scheduler
