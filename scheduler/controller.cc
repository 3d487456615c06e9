#include "scheduler/controller.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>

#include "scheduler/explanation.h"

namespace aex::scheduler {

using blackboard::EntityId;
using blackboard::State;
using nlohmann::json;

const char* Name(Mode mode) {
  switch (mode) {
    case Mode::kAuto:
      return "auto";
    case Mode::kOperator:
      return "operator";
    case Mode::kStep:
      return "step";
  }
  return "?";
}

std::optional<Mode> ParseMode(const std::string& name) {
  if (name == "auto") return Mode::kAuto;
  if (name == "operator") return Mode::kOperator;
  if (name == "step") return Mode::kStep;
  return std::nullopt;
}

namespace {

double WallNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// The object an entity belongs to (itself when it is one); 0 for the workspace.
EntityId ObjectOf(const State& state, EntityId id) {
  const blackboard::Entity* o = state.AncestorOfKind(id, blackboard::EntityKind::kObject);
  return o != nullptr ? o->id : 0;
}

// A place a view was aimed at: its face's point and unit normal.
struct Place {
  std::array<double, 3> point, normal;
  // Within 10 mm and 10 deg of `other`.
  bool Near(const Place& other) const {
    double d2 = 0, dot = 0;
    for (size_t i = 0; i < 3; ++i) {
      d2 += (point[i] - other.point[i]) * (point[i] - other.point[i]);
      dot += normal[i] * other.normal[i];
    }
    return d2 < 0.01 * 0.01 && dot > std::cos(10 * M_PI / 180);
  }
};
// Where view `w` of object.views was aimed; nullopt when the record has none.
std::optional<Place> AimedPlace(const json& w) {
  if (!w.contains("face") || !w["face"].is_object()) return std::nullopt;
  const json& point = w["face"].value("point", json());
  const json& normal = w["face"].value("normal", json());
  if (!point.is_array() || !normal.is_array() || point.size() != 3 || normal.size() != 3)
    return std::nullopt;
  Place out{};
  double norm = 0;
  for (size_t i = 0; i < 3; ++i) {
    if (!point[i].is_number() || !normal[i].is_number()) return std::nullopt;
    out.point[i] = point[i].get<double>();
    out.normal[i] = normal[i].get<double>();
    norm += out.normal[i] * out.normal[i];
  }
  if (norm < 0.25) return std::nullopt;
  for (double& n : out.normal) n /= std::sqrt(norm);
  return out;
}

}  // namespace

Controller::Held Controller::HeldBy(const State& state, EntityId object) {
  Held h;
  std::vector<EntityId> open = {object};
  while (!open.empty()) {
    const EntityId e = open.back();
    open.pop_back();
    // A descriptor verified (or rejected) since counts as progress, as a new one does.
    for (const blackboard::Descriptor* d : state.Descriptors(e))
      h.descriptors.insert({e, d->name + "@" + blackboard::Name(d->status)});
    for (const blackboard::EntityKind kind :
         {blackboard::EntityKind::kSurface, blackboard::EntityKind::kEdge,
          blackboard::EntityKind::kVertex}) {
      for (EntityId c : state.Children(e, kind)) open.push_back(c);
    }
  }
  // A face a view suspected is a new hypothesis to verify, as a new descriptor is.
  if (const blackboard::Descriptor* v = state.Current(object, "object.views")) {
    const json views = json::parse(std::get<blackboard::JsonText>(v->value).text, nullptr, false);
    if (views.is_array()) {
      // A look aimed at a place no look was aimed at before settles a hypothesis of its own
      // (a part of a face, a face of the box): progress, as a suspected face is, whatever it
      // found (random-convex-1071's o2 ended after four looks at one part of one face, with a
      // part of another side, over an undercut, not looked at). Places 10 mm and 10 deg apart.
      std::vector<Place> places;
      for (const json& w : views) {
        if (!w.is_object()) continue;
        if (w.contains("suspected_faces") && w["suspected_faces"].is_array())
          h.suspected += w["suspected_faces"].size();
        const std::optional<Place> place = AimedPlace(w);
        if (!place) continue;
        const bool known = std::any_of(places.begin(), places.end(),
                                       [&](const Place& q) { return place->Near(q); });
        if (!known) places.push_back(*place);
      }
      // Not of an object called concave: its looks at new places, past its arms and towers,
      // read its neighbours more than they settle its own faces (generality --kind concave
      // --noise-seeds 6: misses 40 -> 42, 37.7 -> 40.7 actions an object, with them counted).
      const blackboard::Descriptor* category = state.Current(object, "object.category");
      const bool concave = category != nullptr &&
                           std::holds_alternative<std::string>(category->value) &&
                           std::get<std::string>(category->value) == "concave";
      if (!concave) h.aimed_at = places.size();
    }
  }
  // A face of the model's list to verify settled (measured, or covered where nobody had) is
  // progress too: random-concave-1065's U ended after three looks that each settled a part of
  // a side, before the look across its slot that would have found the slot's far wall.
  if (const blackboard::Descriptor* v = state.Current(object, "object.verification")) {
    const json list = json::parse(std::get<blackboard::JsonText>(v->value).text, nullptr, false);
    if (list.is_object() && list.contains("faces") && list["faces"].is_array())
      h.to_verify = list["faces"].size();
  }
  if (const blackboard::Descriptor* m = state.Current(object, "object.model")) {
    const json model = json::parse(std::get<blackboard::JsonText>(m->value).text, nullptr, false);
    if (model.is_object() && model.contains("features")) {
      json counts = model["features"];
      h.volume_m3 = counts.value("volume_m3", 0.0);
      counts.erase("volume_m3");
      h.features = counts.dump();
    }
  }
  return h;
}

Controller::Controller(const Rulebook* rules, SchedulingPolicy policy, Mode mode, Goal goal)
    : rules_(rules), policy_(std::move(policy)), mode_(mode), goal_(std::move(goal)) {
  for (const SensorRule& s : rules_->sensors()) sensors_[s.name] = SensorState{};
}

std::set<std::string> Controller::Usable() const {
  std::set<std::string> out;
  for (const auto& [name, s] : sensors_) {
    if (s.usable) out.insert(name);
  }
  return out;
}

void Controller::Log(const std::string& who, const std::string& why, const std::string& what) {
  overrides_.push_back({who, why, what, WallNow()});
}

std::vector<Candidate> Controller::Filter(const State& state,
                                          const std::vector<Candidate>& candidates,
                                          std::vector<Excluded>* dropped) const {
  std::vector<Candidate> out;
  for (const Candidate& c : candidates) {
    auto f = failures_.find({c.knowledge_source, c.target});
    if (f != failures_.end() && (f->second.final || f->second.count >= policy_.failures_to_drop)) {
      dropped->push_back({c, f->second.final
                                 ? "out of the arm's reach: " + f->second.last
                                 : "failed " + std::to_string(f->second.count) +
                                       " times on this target; last: " + f->second.last});
      continue;
    }
    // A finished object is left alone by what was tried on it; a mechanism not yet tried there
    // may still find what the others could not (its first action that changes nothing ends it).
    const EntityId object = ObjectOf(state, c.target);
    auto done = finished_.find(object);
    auto tried = tried_.find(object);
    if (done != finished_.end() && !c.settles && tried != tried_.end() &&
        tried->second.count(c.knowledge_source)) {
      dropped->push_back({c, "the object is finished: " + done->second});
      continue;
    }
    out.push_back(c);
  }
  return out;
}

Agenda Controller::Rate(const State& state, const std::vector<Candidate>& candidates) const {
  std::vector<Excluded> dropped;
  const std::vector<Candidate> live = Filter(state, candidates, &dropped);
  Agenda agenda = RateCandidates(*rules_, policy_, control_, Usable(), state, live);
  agenda.excluded.insert(agenda.excluded.end(), dropped.begin(), dropped.end());
  return agenda;
}

bool Controller::StillHolds(const Activation& chosen, const State& state,
                            const std::vector<Candidate>& candidates, std::string* why) const {
  const Agenda agenda = Rate(state, candidates);
  for (const Activation& a : agenda.activations) {
    if (a.knowledge_source == chosen.knowledge_source && a.target == chosen.target) return true;
  }
  for (const Excluded& e : agenda.excluded) {
    if (e.candidate.knowledge_source == chosen.knowledge_source &&
        e.candidate.target == chosen.target) {
      *why = e.reason;
      return false;
    }
  }
  *why = state.entity(chosen.target) == nullptr
             ? "its target is gone"
             : "the knowledge source no longer offers it (its inputs changed)";
  return false;
}

bool Controller::GoalReached(const State& state, std::string* why) const {
  if (goal_.kind == Goal::Kind::kFull) return false;  // full exploration ends when nothing is left
  const std::vector<EntityId> objects = state.EntitiesOfKind(blackboard::EntityKind::kObject);
  if (objects.empty()) return false;
  for (EntityId o : objects) {
    if (goal_.kind == Goal::Kind::kRecognition) {
      // Down to surfaces: every object's surfaces have planes, and it has some.
      const auto surfaces = state.Children(o, blackboard::EntityKind::kSurface);
      if (surfaces.empty()) return false;
      for (EntityId s : surfaces) {
        if (state.Current(s, "surface.plane") == nullptr) return false;
      }
    } else {
      for (const std::string& d : goal_.descriptors) {
        if (state.Current(o, d) == nullptr) return false;
      }
    }
  }
  *why = goal_.kind == Goal::Kind::kRecognition
             ? "goal reached: every object is explored down to its surfaces"
             : "goal reached: every object has the requested descriptors";
  return true;
}

Choice Controller::Decide(const State& state, const std::vector<Candidate>& candidates) {
  Choice choice;
  // What earlier actions found and nothing will settle any more is measured now.
  for (auto it = unsettled_.begin(); it != unsettled_.end();) {
    const EntityId object = (it++)->first;
    const bool settling = std::any_of(
        candidates.begin(), candidates.end(),
        [&](const Candidate& c) { return c.settles && ObjectOf(state, c.target) == object; });
    if (!settling) Settle(object, state);
  }
  const Agenda agenda = Rate(state, candidates);
  JsonTextObject explanation;
  explanation.SetString("mode", Name(mode_));
  std::string list = "[";
  for (const Activation& a : agenda.activations) {
    if (list.size() > 1) list.push_back(',');
    AppendActivationJson(a, &list);
  }
  list.push_back(']');
  explanation.SetRaw("candidates", std::move(list));
  std::string excluded = "[";
  for (const Excluded& e : agenda.excluded) {
    if (excluded.size() > 1) excluded.push_back(',');
    excluded.append("{\"knowledge_source\":");
    AppendJsonString(e.candidate.knowledge_source, &excluded);
    excluded.append(",\"reason\":");
    AppendJsonString(e.reason, &excluded);
    excluded.append(",\"target\":" + std::to_string(e.candidate.target) + "}");
  }
  excluded.push_back(']');
  explanation.SetRaw("excluded", std::move(excluded));

  std::string why;
  if (!aborted_.empty()) {
    choice.stop_reason = "aborted by the operator: " + aborted_;
  } else if (GoalReached(state, &why)) {
    choice.stop_reason = why;
  } else if (actions_ >= policy_.max_actions) {
    choice.stop_reason =
        "action limit reached: " + std::to_string(actions_) + " actions (rules/scheduling.json)";
  } else if (agenda.activations.empty() && !chosen_) {
    choice.stop_reason = "nothing applicable is left";
  }
  if (!choice.stop_reason.empty()) {
    explanation.SetString("stop", choice.stop_reason);
    choice.explanation_json = explanation.Text();
    return choice;
  }
  const auto settle = std::find_if(agenda.activations.begin(), agenda.activations.end(),
                                   [](const Activation& a) { return a.settles; });
  if (settle != agenda.activations.end()) {
    choice.run = *settle;
    choice.chooser = "rules";
    explanation.SetString(
        "settles", "what sensing found on its target is integrated before anything else is chosen");
    explanation.SetRaw("winner", ActivationText(*choice.run));
    explanation.SetString("chooser", choice.chooser);
    choice.explanation_json = explanation.Text();
    return choice;
  }
  if (chosen_) {
    const auto [ks, target] = *chosen_;
    chosen_.reset();
    for (const Activation& a : agenda.activations) {
      if (a.knowledge_source == ks && a.target == target) choice.run = a;
    }
    if (!choice.run) {
      explanation.SetString("refused", "the operator's choice " + ks + " on " +
                                           std::to_string(target) +
                                           " no longer holds (not on the agenda)");
      choice.waiting = true;
      choice.chooser = "operator";
      choice.explanation_json = explanation.Text();
      return choice;
    }
    choice.chooser = "operator";
    explanation.SetString("operator", chosen_by_);
  } else if (paused_ || mode_ == Mode::kOperator) {
    choice.waiting = true;
    explanation.SetString("waiting", paused_ ? "paused" : "for the operator's choice");
    choice.explanation_json = explanation.Text();
    return choice;
  } else {
    choice.run = agenda.activations.front();
    choice.chooser = "rules";
  }
  if (const EntityId object = ObjectOf(state, choice.run->target); object != 0) {
    held_before_.emplace(object, HeldBy(state, object));
  } else {
    held_before_.reset();
  }
  explanation.SetRaw("winner", ActivationText(*choice.run));
  explanation.SetString("chooser", choice.chooser);
  choice.explanation_json = explanation.Text();
  if (mode_ == Mode::kStep) paused_ = true;
  return choice;
}

void Controller::CountFailure(const std::string& knowledge_source, const std::string& sensor,
                              EntityId target, blackboard::FailureKind failure,
                              const std::string& reason) {
  if (sensor != "none") {
    SensorState& s = sensors_[sensor];
    // Failures that are the sensor's (not the target's or the arm's reach) count against it.
    if (failure == blackboard::FailureKind::kSensorFault) {
      ++s.failures;
      if (++s.consecutive_failures >= policy_.sensor_failures_to_disable && s.usable) {
        s.usable = false;
        s.reason =
            "failed " + std::to_string(s.consecutive_failures) + " times in a row; last: " + reason;
        degraded_[sensor] = s.reason;
      }
    } else if (failure == blackboard::FailureKind::kNone) {
      s.consecutive_failures = 0;
    }
  }
  if (failure != blackboard::FailureKind::kNone) {
    Failures& f = failures_[{knowledge_source, target}];
    ++f.count;
    f.last = reason;
    // Trying again would not help: the arm cannot take the pose.
    f.final = f.final || failure == blackboard::FailureKind::kUnreachable;
  }
}

void Controller::Record(const Activation& ran, const Outcome& outcome, const State& after) {
  if (!ran.settles) ++actions_;
  if (ran.sensor != "none") ++sensors_[ran.sensor].runs;
  CountFailure(ran.knowledge_source, ran.sensor, ran.target,
               outcome.failed ? outcome.failure : blackboard::FailureKind::kNone, outcome.reason);
  const EntityId object = ObjectOf(after, ran.target);
  if (object != 0 && !ran.settles) tried_[object].insert(ran.knowledge_source);
  std::optional<Held> before;
  if (held_before_ && held_before_->first == object) before = std::move(held_before_->second);
  held_before_.reset();
  if (object == 0) return;
  if (ran.settles) {
    Settle(object, after);
    return;
  }
  if (outcome.failed) {
    // Nothing was found: no progress, whatever is still unsettled from before.
    Settle(object, after);
    Progressed(object, false);
  } else {
    auto [it, fresh] = unsettled_.try_emplace(object);
    if (fresh) it->second.before = std::move(before);
    it->second.posted = it->second.posted || outcome.descriptors > 0;
    if (!fresh) Progressed(object, false);  // an earlier unsettled action; judged together
  }
}

void Controller::Progressed(EntityId object, bool changed) {
  std::vector<bool>& p = progress_[object];
  p.push_back(changed);
  if (changed) {  // alive again: what was tried may be tried again
    finished_.erase(object);
    tried_.erase(object);
  }
  const int w = policy_.progress_window;
  if (static_cast<int>(p.size()) >= w &&
      std::none_of(p.end() - w, p.end(), [](bool c) { return c; })) {
    finished_[object] = "no progress over its last " + std::to_string(w) + " actions";
  }
}

void Controller::Settle(EntityId object, const State& now) {
  auto it = unsettled_.find(object);
  if (it == unsettled_.end()) return;
  const Unsettled u = std::move(it->second);
  unsettled_.erase(it);
  bool changed = false;
  if (!u.before) {
    changed = u.posted;  // not chosen here: what it posted
  } else {
    const Held held = HeldBy(now, object);
    const Held& before = *u.before;
    for (const auto& d : held.descriptors) changed = changed || !before.descriptors.count(d);
    changed = changed || held.features != before.features || held.suspected > before.suspected ||
              held.to_verify < before.to_verify || held.aimed_at > before.aimed_at;
    changed = changed || std::abs(held.volume_m3 - before.volume_m3) >=
                             policy_.min_progress * std::max(before.volume_m3, 1e-12);
  }
  Progressed(object, changed);
}

void Controller::Replay(const blackboard::Action& action) {
  if (action.state == blackboard::ActionState::kRunning) return;
  if (action.sensor != "none") ++sensors_[action.sensor].runs;
  if (action.knowledge_source != "operator.workspace" && action.sensor != "none") ++actions_;
  // An interrupted action is redone: it counts against nothing.
  if (action.state == blackboard::ActionState::kInterrupted) return;
  CountFailure(action.knowledge_source, action.sensor, action.target,
               action.state == blackboard::ActionState::kFailed ? action.failure
                                                                : blackboard::FailureKind::kNone,
               action.reason);
}

Status Controller::Choose(const std::string& ks, EntityId target, const std::string& who,
                          const std::string& why) {
  if (ks.empty()) return InvalidArgument("choose: name a knowledge source");
  chosen_ = std::make_pair(ks, target);
  chosen_by_ = who + ": " + why;
  Log(who, why, "run " + ks + " on " + std::to_string(target));
  return Status::Ok();
}

Status Controller::BanSensor(const std::string& sensor, bool banned, const std::string& who,
                             const std::string& why) {
  if (rules_->sensor(sensor) == nullptr)
    return InvalidArgument("ban: unknown sensor '" + sensor +
                           "'; expected one of rules/sensors.json");
  if (banned) {
    control_.banned_sensors.insert(sensor);
  } else {
    control_.banned_sensors.erase(sensor);
  }
  Log(who, why, (banned ? "ban sensor " : "allow sensor ") + sensor);
  return Status::Ok();
}

Status Controller::PreferSensor(const std::string& sensor, double factor, const std::string& who,
                                const std::string& why) {
  if (rules_->sensor(sensor) == nullptr)
    return InvalidArgument("prefer: unknown sensor '" + sensor +
                           "'; expected one of rules/sensors.json");
  if (!(factor > 0))
    return InvalidArgument("prefer: the factor must be > 0 (below 1 prefers, above 1 avoids)");
  control_.sensor_preference[sensor] = factor;
  Log(who, why, "prefer sensor " + sensor + " by factor " + std::to_string(factor));
  return Status::Ok();
}

Status Controller::DisableSource(const std::string& ks, bool disabled, const std::string& who,
                                 const std::string& why) {
  if (ks.empty()) return InvalidArgument("disable: name a knowledge source");
  if (disabled) {
    control_.disabled_sources.insert(ks);
  } else {
    control_.disabled_sources.erase(ks);
  }
  Log(who, why, (disabled ? "disable " : "enable ") + ks);
  return Status::Ok();
}

Status Controller::SetRuleWeight(const std::string& rule, double factor, const std::string& who,
                                 const std::string& why) {
  const bool known = std::any_of(policy_.rules.begin(), policy_.rules.end(),
                                 [&](const SchedulingRule& r) { return r.name == rule; });
  if (!known)
    return InvalidArgument("weight: no scheduling rule named '" + rule +
                           "' in rules/scheduling.json");
  if (!(factor > 0)) return InvalidArgument("weight: the factor must be > 0");
  control_.rule_weight[rule] = factor;
  Log(who, why, "rule " + rule + " weight " + std::to_string(factor));
  return Status::Ok();
}

void Controller::SetMode(Mode mode, const std::string& who, const std::string& why) {
  mode_ = mode;
  if (mode != Mode::kStep) paused_ = false;
  Log(who, why, std::string("mode ") + Name(mode));
}

void Controller::Pause(const std::string& who, const std::string& why) {
  paused_ = true;
  Log(who, why, "pause");
}

void Controller::Resume(const std::string& who, const std::string& why) {
  paused_ = false;
  Log(who, why, "resume");
}

void Controller::Abort(const std::string& who, const std::string& why) {
  aborted_ = who + ": " + why;
  Log(who, why, "abort");
}

void Controller::Reload(SchedulingPolicy policy, const std::string& who) {
  policy_ = std::move(policy);
  Log(who, "rules reloaded", "reload rules");
}

void Controller::SetSensorUsable(const std::string& sensor, bool usable,
                                 const std::string& reason) {
  SensorState& s = sensors_[sensor];
  s.usable = usable;
  s.reason = usable ? "" : reason;
  if (!usable) degraded_[sensor] = reason;
}

void Controller::NoteSensorDegraded(const std::string& sensor, const std::string& reason) {
  auto s = sensors_.find(sensor);
  if (s != sensors_.end() && !s->second.usable) return;  // its unusable reason stands
  degraded_[sensor] = reason;
}

}  // namespace aex::scheduler
