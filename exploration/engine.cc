#include "exploration/engine.h"

#include <ctime>
#include <exception>
#include <nlohmann/json.hpp>
#include <sstream>

#include "knowledge_sources/integration/source.h"

namespace aex::exploration {

namespace {

using namespace aex::blackboard;
using geometry::Vec3;
using nlohmann::json;

double CpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

std::string HealthText(const drivers::Health& h) {
  return "the device reports " + std::string(drivers::Name(h.state)) +
         (h.reason.empty() ? "" : ": " + h.reason);
}

bool Unusable(const drivers::Health& h) {
  return h.state == drivers::HealthState::kUnavailable || h.state == drivers::HealthState::kFailed;
}

}  // namespace

Engine::~Engine() = default;

Result<std::unique_ptr<Engine>> Engine::Open(Cell* cell, const EngineOptions& options) {
  std::unique_ptr<Engine> e(new Engine());
  e->cpu_start_s_ = CpuSeconds();
  e->cell_ = cell;
  e->options_ = options;
  Result<rules::Rulebook> rules = rules::Rulebook::LoadDirectory(options.rules_dir);
  if (!rules.ok()) return rules.status();
  e->rules_ = std::make_unique<rules::Rulebook>(std::move(*rules));
  Result<rules::SchedulingPolicy> policy =
      rules::LoadSchedulingPolicy(options.rules_dir + "/scheduling.json", *e->rules_);
  if (!policy.ok()) return policy.status();
  for (const auto& [sensor, why] : options.disabled) {
    if (e->rules_->sensor(sensor) == nullptr) {
      return InvalidArgument("unknown sensor '" + sensor +
                             "' to disable; expected one of rules/sensors.json");
    }
  }

  for (const std::string& refusal : e->registry_.LoadDirectory(options.plugin_dir, *e->rules_))
    e->log_.push_back(refusal);
  if (e->registry_.knowledge_sources().empty()) {
    return FailedPrecondition(options.plugin_dir + ": no knowledge-source plugins loaded");
  }
  if (std::string refused = e->registry_.Add(
          knowledge_sources::integration::MakeIntegrationSource(), "aexd", *e->rules_);
      !refused.empty()) {
    return FailedPrecondition(refused);
  }

  BlackboardOptions bb_options;
  AEX_RETURN_IF_ERROR(e->rules_->RegisterDescriptors(&bb_options.registry));
  if (options.db_path.empty()) {
    e->bb_ = Blackboard::OpenInMemory(std::move(bb_options));
  } else {
    Result<std::unique_ptr<Blackboard>> bb =
        Blackboard::OpenFile(options.db_path, std::move(bb_options));
    if (!bb.ok()) return bb.status();
    e->bb_ = std::move(*bb);
  }

  e->controller_ = std::make_unique<scheduler::Controller>(e->rules_.get(), *policy, options.mode);
  AEX_RETURN_IF_ERROR(e->StartOrResume());
  for (const scheduler::SensorRule& s : e->rules_->sensors()) {
    const drivers::Health h = cell->SensorHealth(s.name);
    if (Unusable(h)) e->controller_->SetSensorUsable(s.name, false, HealthText(h));
  }
  for (const auto& [sensor, why] : options.disabled)
    e->controller_->SetSensorUsable(sensor, false, why);
  return e;
}

Status Engine::StartOrResume() {
  const Snapshot s = bb_->snapshot();
  // The newest session of the database is resumed when it is this cell's.
  if (s->session_count() > 0) {
    const Session* last = s->session(static_cast<SessionId>(s->session_count()));
    if (last->name != cell_->name()) {
      return FailedPrecondition(options_.db_path + ": the database holds the exploration of '" +
                                last->name + "', not of '" + cell_->name() +
                                "'; give another database or remove this one");
    }
    session_ = last->id;
    resumed_ = true;
    int redone = 0;
    for (size_t id = 1; id <= s->action_count(); ++id) {
      const Action* a = s->action(static_cast<ActionId>(id));
      if (a->session != session_) continue;
      controller_->Replay(*a);
      redone += a->state == ActionState::kInterrupted;
    }
    // The session's last decision says whether it had stopped (a stop runs nothing).
    for (size_t id = s->decision_count(); id >= 1; --id) {
      const Decision* d = s->decision(static_cast<DecisionId>(id));
      if (d->session != session_) continue;
      if (d->knowledge_source.empty()) {
        const json why = json::parse(d->explanation_json, nullptr, /*allow_exceptions=*/false);
        if (why.is_object() && why.contains("stop") && why["stop"].is_string())
          resumed_stop_ = why["stop"].get<std::string>();
      }
      break;
    }
    log_.push_back("resumed session " + std::to_string(session_) + " (" + last->name +
                   "): " + std::to_string(s->action_count()) + " actions on the blackboard" +
                   (redone > 0
                        ? ", " + std::to_string(redone) + " interrupted (redone when still offered)"
                        : ""));
    return Status::Ok();
  }
  Result<SessionId> session = bb_->StartSession(cell_->name());
  if (!session.ok()) return session.status();
  session_ = *session;
  Result<ActionId> setup = bb_->BeginAction({session_, "operator.workspace", "none", 0});
  if (!setup.ok()) return setup.status();
  ActionBatch ws;
  EntityRef w = ws.NewEntity(EntityKind::kWorkspace, {}, "cell");
  ws.PostDescriptor(w, "workspace.bounds", cell_->workspace());
  if (!options_.force_calibration_json.empty()) {
    ws.PostDescriptor(w, "workspace.force_calibration",
                      blackboard::JsonText{options_.force_calibration_json},
                      blackboard::PostOptions::WithStatus(DescriptorStatus::kVerified));
  }
  Result<CommitReceipt> r = bb_->Commit(*setup, std::move(ws));
  return r.ok() ? Status::Ok() : r.status();
}

knowledge_sources::KnowledgeSource* Engine::Source(const std::string& name) const {
  return registry_.Find(name);
}

std::vector<scheduler::Candidate> Engine::Offered(const State& at) const {
  // The sensors on the arm cannot work on an object the arm cannot get over: checked with the
  // tool straight down 15 cm over the object's position, before the activation is rated.
  drivers::Arm* arm = cell_->devices().arm;
  const auto reach = [&](EntityId target, const std::string& sensor) -> std::string {
    if (sensor == "none" || sensor == "vision" || arm == nullptr) return "";
    const Entity* object = at.AncestorOfKind(target, EntityKind::kObject);
    const Descriptor* p = object != nullptr ? at.Current(object->id, "object.position") : nullptr;
    if (p == nullptr) return "";
    const Vec3 x = std::get<Vec3>(p->value);
    std::string why;
    if (arm->Reachable(geometry::Pose::FromRpy(x + Vec3(0, 0, 0.15), M_PI, 0, 0), &why)) return "";
    return why;
  };
  std::vector<scheduler::Candidate> out;
  for (const auto& ks : registry_.knowledge_sources()) {
    const knowledge_sources::Spec& spec = ks->spec();
    for (EntityId t : ks->Targets(at)) {
      scheduler::Candidate c{spec.name, spec.sensor, t, spec.produces, reach(t, spec.sensor)};
      c.settles = spec.settles;
      c.why = ks->Why(at, t);
      for (const std::string& d : spec.produces) {
        if (auto x = ks->Expected(at, d)) c.expected[d] = {x->error, x->why};
      }
      out.push_back(std::move(c));
    }
  }
  return out;
}

scheduler::Agenda Engine::Offer() const {
  const Snapshot s = bb_->snapshot();
  return controller_->Rate(*s, Offered(*s));
}

Status Engine::Choose(const std::string& knowledge_source, EntityId target, const std::string& who,
                      const std::string& why) {
  return controller_->Choose(knowledge_source, target, who, why);
}

void Engine::Abort(const std::string& who, const std::string& why) {
  {
    std::lock_guard<std::mutex> lock(abort_mu_);
    abort_who_ = who;
    abort_why_ = why;
  }
  abort_requested_.store(true);
  if (drivers::Arm* arm = cell_->devices().arm) arm->Stop();
}

void Engine::ApplyAbort() {
  if (!abort_requested_.load() || controller_->aborted()) return;
  std::lock_guard<std::mutex> lock(abort_mu_);
  controller_->Abort(abort_who_, abort_why_);
}

Status Engine::ReloadRules(const std::string& who) {
  Result<rules::SchedulingPolicy> again =
      rules::LoadSchedulingPolicy(options_.rules_dir + "/scheduling.json", *rules_);
  json entry = {{"after_actions", controller_->actions()}, {"ok", again.ok()}};
  if (!again.ok()) {
    entry["error"] = again.status().message();
    reloads_.push_back(entry.dump());
    log_.push_back("   rules reload refused, the rules in force stay: " + again.status().message());
    return again.status();
  }
  controller_->Reload(*again, who);
  reloads_.push_back(entry.dump());
  log_.push_back("   rules reloaded");
  return Status::Ok();
}

void Engine::PollHealth() {
  for (const scheduler::SensorRule& sr : rules_->sensors()) {
    const drivers::Health h = cell_->SensorHealth(sr.name);
    if (Unusable(h)) {
      if (controller_->sensors().at(sr.name).usable)
        controller_->SetSensorUsable(sr.name, false, HealthText(h));
    } else if (h.state == drivers::HealthState::kDegraded) {
      controller_->NoteSensorDegraded(sr.name, HealthText(h));
    }
  }
}

Result<StepResult> Engine::RunAndCommit(const scheduler::Activation& a,
                                        const scheduler::Choice& choice, const Snapshot& state) {
  knowledge_sources::KnowledgeSource* ks = Source(a.knowledge_source);
  Result<ActionId> action = bb_->BeginAction({session_, a.knowledge_source, a.sensor, a.target});
  if (!action.ok()) return action.status();
  Decision d;
  d.session = session_;
  d.chooser = choice.chooser;
  d.knowledge_source = a.knowledge_source;
  d.target = a.target;
  d.action = *action;
  d.explanation_json = choice.explanation_json;
  if (Result<DecisionId> rec = bb_->RecordDecision(d); !rec.ok()) return rec.status();

  ActionBatch batch;
  try {
    ks->Run(a.target, *state, cell_->devices(), &batch);
  } catch (const std::exception& e) {
    batch = ActionBatch();
    batch.Fail(FailureKind::kCrashed, "the knowledge source threw: " + std::string(e.what()));
  } catch (...) {
    batch = ActionBatch();
    batch.Fail(FailureKind::kCrashed,
               "the knowledge source threw something that is not an exception");
  }
  StepResult r;
  r.kind = StepResult::Kind::kRan;
  r.activation = a;
  r.chooser = choice.chooser;
  r.action = *action;
  r.outcome = {batch.failed(), batch.failure(), batch.reason(), batch.posts().size(),
               batch.robot_time_s()};
  Result<CommitReceipt> committed = bb_->Commit(*action, std::move(batch));
  if (!committed.ok()) {
    // What the knowledge source posted is refused: the action fails, never left running.
    r.outcome = {true, FailureKind::kRefused,
                 "refused by the blackboard: " + committed.status().message(), 0,
                 r.outcome.robot_time_s};
    ActionBatch fail;
    fail.Fail(FailureKind::kRefused, r.outcome.reason);
    fail.set_robot_time_s(r.outcome.robot_time_s);
    if (Result<CommitReceipt> f = bb_->Commit(*action, std::move(fail)); !f.ok()) return f.status();
  }
  controller_->Record(a, r.outcome, *bb_->snapshot());
  PollHealth();
  std::ostringstream line;
  line << controller_->actions() << ". " << a.knowledge_source << " on " << a.target << " ("
       << choice.chooser << ", rating " << a.rating
       << "): " << (r.outcome.failed ? "failed: " + r.outcome.reason : "ok");
  log_.push_back(line.str());
  return r;
}

Result<StepResult> Engine::Step() {
  ApplyAbort();
  Snapshot state = bb_->snapshot();
  scheduler::Choice choice = controller_->Decide(*state, Offered(*state));
  StepResult r;
  if (!choice.stop_reason.empty()) {
    r.kind = StepResult::Kind::kStopped;
    r.stop_reason = choice.stop_reason;
    return r;
  }
  if (!choice.run) {
    r.kind = StepResult::Kind::kWaiting;
    r.why = controller_->paused() ? "paused" : "waiting for the operator's choice";
    return r;
  }
  const scheduler::Activation a = *choice.run;
  if (before_run_ && !a.settles) before_run_(a);
  // The check once more just before the run, on the blackboard and the overrides as they are
  // now (another thread may have aborted, an operator may have changed something).
  ApplyAbort();
  Snapshot now = bb_->snapshot();
  std::string why;
  if (controller_->aborted() || !controller_->StillHolds(a, *now, Offered(*now), &why)) {
    if (controller_->aborted()) why = "aborted";
    r.kind = StepResult::Kind::kRecheck;
    r.activation = a;
    r.why = why;
    log_.push_back("   " + a.knowledge_source + " on " + std::to_string(a.target) +
                   " no longer holds (" + why + "); deciding again");
    return r;
  }
  return RunAndCommit(a, choice, now);
}

Result<int> Engine::Settle() {
  int ran = 0;
  while (true) {
    Snapshot state = bb_->snapshot();
    std::vector<scheduler::Candidate> due;
    for (scheduler::Candidate& c : Offered(*state)) {
      if (c.settles) due.push_back(std::move(c));
    }
    if (due.empty()) return ran;
    const scheduler::Agenda agenda = controller_->Rate(*state, due);
    if (agenda.activations.empty()) return ran;
    scheduler::Choice choice;
    choice.chooser = "rules";
    choice.explanation_json = json{{"settles", "the data integration after the last step"}}.dump();
    Result<StepResult> r = RunAndCommit(agenda.activations.front(), choice, state);
    if (!r.ok()) return r.status();
    ++ran;
  }
}

Status Engine::Stop(const std::string& reason, const std::string& mode) {
  json degraded = json::object();
  for (const auto& [sensor, why] : controller_->degraded()) degraded[sensor] = why;
  json reloads = json::array();
  for (const std::string& r : reloads_) reloads.push_back(json::parse(r));
  Decision d;
  d.session = session_;
  d.chooser = "rules";
  d.knowledge_source = "";  // a decision to stop runs nothing
  d.explanation_json = json{
      {"stop", reason},
      {"mode", mode.empty() ? std::string(scheduler::Name(controller_->mode())) : mode},
      {"degraded", degraded},
      {"reloads", reloads},
      {"compute_s",
       CpuSeconds() -
           cpu_start_s_}}.dump();
  log_.push_back("stopped: " + reason);
  Result<DecisionId> rec = bb_->RecordDecision(d);
  return rec.ok() ? Status::Ok() : rec.status();
}

}  // namespace aex::exploration
