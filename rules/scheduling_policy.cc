#include "rules/scheduling_policy.h"

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "rules/rules_json.h"

namespace aex::rules {

using namespace rules_json;

namespace {

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

Result<SchedulingPolicy> ParseSchedulingPolicy(const RulesText& file, const Rulebook& rules) {
  Result<json> root = ParseJson(file);
  if (!root.ok()) return root.status();
  const Where where(file.name);
  AEX_RETURN_IF_ERROR(CheckFormat(where, *root, "aex-scheduling/1"));
  AEX_RETURN_IF_ERROR(CheckKeys(where, *root, {"format", "rules"}, {"about", "weights", "stop"}));
  SchedulingPolicy policy;
  if (root->contains("weights")) {
    const Where w = where.At("weights");
    AEX_RETURN_IF_ERROR(
        CheckKeys(w, (*root)["weights"], {}, {"complexity_per_s", "accuracy_exponent"}));
    if ((*root)["weights"].contains("accuracy_exponent")) {
      Result<double> v = GetNumber(w, (*root)["weights"], "accuracy_exponent");
      if (!v.ok()) return v.status();
      if (*v < 0) return w.Error("'accuracy_exponent' must be >= 0, got " + Number(*v));
      policy.accuracy_exponent = *v;
    }
    if ((*root)["weights"].contains("complexity_per_s")) {
      Result<double> v = GetNumber(w, (*root)["weights"], "complexity_per_s");
      if (!v.ok()) return v.status();
      if (*v < 0) return w.Error("'complexity_per_s' must be >= 0, got " + Number(*v));
      policy.complexity_weight_per_s = *v;
    }
  }
  if (root->contains("stop")) {
    const Where w = where.At("stop");
    const json& stop = (*root)["stop"];
    AEX_RETURN_IF_ERROR(CheckKeys(w, stop, {},
                                  {"progress_window", "failures_to_drop",
                                   "sensor_failures_to_disable", "max_actions", "min_progress"}));
    if (stop.contains("min_progress")) {
      Result<double> v = GetNumber(w, stop, "min_progress");
      if (!v.ok()) return v.status();
      if (!(*v >= 0 && *v < 1))
        return w.Error("'min_progress' must be a fraction in [0, 1), got " + Number(*v));
      policy.min_progress = *v;
    }
    for (auto [key, field] : std::initializer_list<std::pair<const char*, int*>>{
             {"progress_window", &policy.progress_window},
             {"failures_to_drop", &policy.failures_to_drop},
             {"sensor_failures_to_disable", &policy.sensor_failures_to_disable},
             {"max_actions", &policy.max_actions}}) {
      if (!stop.contains(key)) continue;
      Result<double> v = GetNumber(w, stop, key);
      if (!v.ok()) return v.status();
      if (*v < 1 || *v != static_cast<int>(*v))
        return w.Error(Quoted(key) + " must be a whole number >= 1, got " + Number(*v));
      *field = static_cast<int>(*v);
    }
  }
  const json& list = (*root)["rules"];
  if (!list.is_array()) return where.Error("'rules' must be an array, got " + TypeName(list));
  std::set<std::string> names;
  std::vector<std::string> kinds = {"workspace", "object", "surface", "edge", "vertex"};
  for (size_t i = 0; i < list.size(); ++i) {
    Where w = where.At("rules[" + std::to_string(i) + "]");
    const json& r = list[i];
    AEX_RETURN_IF_ERROR(CheckKeys(w, r, {"name", "about"}, {"when", "multiply", "exclude"}));
    SchedulingRule rule;
    Result<std::string> name = GetString(w, r, "name");
    if (!name.ok()) return name.status();
    rule.name = *name;
    w = where.At("rules[" + std::to_string(i) + "] (" + rule.name + ")");
    if (!names.insert(rule.name).second) return w.Error("a second rule named " + Quoted(rule.name));
    Result<std::string> about = GetString(w, r, "about");
    if (!about.ok()) return about.status();
    rule.about = *about;
    if (r.contains("multiply") == r.contains("exclude")) {
      return w.Error("expected exactly one of 'multiply' (a factor) or 'exclude' (true)");
    }
    if (r.contains("multiply")) {
      Result<double> m = GetNumber(w, r, "multiply");
      if (!m.ok()) return m.status();
      if (*m <= 0) return w.Error("'multiply' must be > 0, got " + Number(*m));
      rule.multiply = *m;
    } else {
      if (!r["exclude"].is_boolean() || !r["exclude"].get<bool>())
        return w.Error("'exclude' must be true");
      rule.exclude = true;
    }
    if (r.contains("when")) {
      const Where c = w.At("when");
      const json& when = r["when"];
      AEX_RETURN_IF_ERROR(CheckKeys(
          c, when, {},
          {"knowledge_source", "sensor", "target_kind", "descriptors", "hypothesis_pending"}));
      for (auto [key, field] : std::initializer_list<std::pair<const char*, std::string*>>{
               {"knowledge_source", &rule.knowledge_source},
               {"sensor", &rule.sensor},
               {"target_kind", &rule.target_kind}}) {
        Result<std::string> v = GetString(c, when, key);
        if (!v.ok()) return v.status();
        *field = *v;
      }
      if (!rule.sensor.empty() && rule.sensor != "none" && rules.sensor(rule.sensor) == nullptr) {
        std::vector<std::string> all;
        for (const auto& s : rules.sensors()) all.push_back(s.name);
        return c.Error("unknown sensor " + Quoted(rule.sensor) + "; " +
                       ExpectedOneOf(rule.sensor, all));
      }
      if (!rule.target_kind.empty() &&
          std::find(kinds.begin(), kinds.end(), rule.target_kind) == kinds.end()) {
        return c.Error("unknown target_kind " + Quoted(rule.target_kind) + "; " +
                       ExpectedOneOf(rule.target_kind, kinds));
      }
      if (when.contains("descriptors")) {
        const json& d = when["descriptors"];
        if (!d.is_object())
          return c.Error("'descriptors' must be an object of name: value, got " + TypeName(d));
        for (auto it = d.begin(); it != d.end(); ++it) {
          const std::string n = it.key()[0] == '!' ? it.key().substr(1) : it.key();
          if (rules.descriptor(n) == nullptr) {
            std::vector<std::string> all;
            for (const auto& x : rules.descriptors()) all.push_back(x.name);
            return c.Error("unknown descriptor " + Quoted(n) + "; " + ExpectedOneOf(n, all));
          }
          if (!it->is_string())
            return c.Error("descriptor " + Quoted(it.key()) +
                           " must name a text value (\"\" for any)");
          rule.descriptors[it.key()] = it->get<std::string>();
        }
      }
      if (when.contains("hypothesis_pending")) {
        if (!when["hypothesis_pending"].is_boolean())
          return c.Error("'hypothesis_pending' must be true or false");
        rule.hypothesis_pending = when["hypothesis_pending"].get<bool>();
      }
    }
    policy.rules.push_back(std::move(rule));
  }
  return policy;
}

Result<SchedulingPolicy> LoadSchedulingPolicy(const std::string& path, const Rulebook& rules) {
  std::ifstream in(path);
  if (!in) return NotFound(path + ": cannot read the scheduling rules");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseSchedulingPolicy(RulesText{path, text.str()}, rules);
}

}  // namespace aex::rules
