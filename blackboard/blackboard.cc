#include "blackboard/blackboard.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include "blackboard/memory_store.h"

namespace aex::blackboard {

namespace {

std::string Count(size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

Status CheckUncertainty(const Uncertainty& u, const std::string& where) {
  if (u.confidence && !(*u.confidence >= 0.0 && *u.confidence <= 1.0)) {
    return InvalidArgument(where + ": confidence " + std::to_string(*u.confidence) +
                           " is outside [0, 1]");
  }
  const size_t n = u.covariance.size();
  if (n > 0) {
    const auto side = static_cast<size_t>(std::lround(std::sqrt(static_cast<double>(n))));
    if (side * side != n) {
      return InvalidArgument(where + ": a covariance of " + std::to_string(n) +
                             " numbers is not a square matrix");
    }
    for (double c : u.covariance) {
      if (!std::isfinite(c)) return InvalidArgument(where + ": the covariance is not finite");
    }
  }
  return Status::Ok();
}

}  // namespace

Blackboard::Blackboard(std::unique_ptr<Store> store, BlackboardOptions options)
    : options_(std::move(options)), store_(std::move(store)), state_(std::make_shared<State>()) {}

Blackboard::~Blackboard() = default;

Result<std::unique_ptr<Blackboard>> Blackboard::OpenFile(const std::string& path,
                                                         BlackboardOptions options,
                                                         const SqliteOptions& sqlite) {
  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(path, sqlite);
  if (!store.ok()) return store.status();
  return Open(std::move(store).value(), std::move(options));
}

Result<std::unique_ptr<Blackboard>> Blackboard::Open(std::unique_ptr<Store> store,
                                                     BlackboardOptions options) {
  std::unique_ptr<Blackboard> bb(new Blackboard(std::move(store), std::move(options)));
  Result<StoredData> data = bb->store_->Load();
  if (!data.ok()) return data.status();
  AEX_RETURN_IF_ERROR(bb->Rebuild(*data));
  AEX_RETURN_IF_ERROR(bb->InterruptRunning());
  return bb;
}

std::unique_ptr<Blackboard> Blackboard::OpenInMemory(BlackboardOptions options) {
  Result<std::unique_ptr<Blackboard>> bb =
      Open(std::make_unique<MemoryStore>(), std::move(options));
  // An empty memory store always loads.
  return std::move(bb).value();
}

double Blackboard::Now() const {
  if (options_.wall_clock) return options_.wall_clock();
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

Snapshot Blackboard::snapshot() const {
  std::lock_guard<std::mutex> lock(state_mu_);
  return state_;
}

std::shared_ptr<State> Blackboard::WorkingCopy() const {
  return std::make_shared<State>(*snapshot());
}

void Blackboard::Publish(std::shared_ptr<State> next) {
  std::shared_ptr<const State> old;
  {
    std::lock_guard<std::mutex> lock(state_mu_);
    old = std::move(state_);
    state_ = std::move(next);
  }
  // `old` is released here, outside the lock.
}

Status Blackboard::Rebuild(const StoredData& data) {
  auto next = std::make_shared<State>();
  const std::string where = store_->Describe();
  std::vector<Event> events;
  for (const Session& s : data.sessions) {
    next->AddSession(s);
    events.push_back({s.seq, EventKind::kSessionStarted, s.id, 0, 0});
  }
  for (const Action& a : data.actions) {
    if (a.session != 0 && next->session(a.session) == nullptr) {
      return Corrupt(where + ": action " + std::to_string(a.id) + " names unknown session " +
                     std::to_string(a.session));
    }
    next->AddAction(a);
    events.push_back({a.seq, EventKind::kActionStarted, a.id, a.id, a.target});
    if (a.finished_seq != 0) {
      events.push_back({a.finished_seq, EventKind::kActionFinished, a.id, a.id, a.target});
    }
  }
  for (const Entity& e : data.entities) {
    const Entity* parent = next->entity(e.parent);
    const auto want = ParentKind(e.kind);
    if ((e.parent != 0 && parent == nullptr) || (parent != nullptr && want != parent->kind) ||
        (e.parent == 0 && want.has_value())) {
      return Corrupt(where + ": entity " + std::to_string(e.id) + " (" + Name(e.kind) +
                     ") has a parent that does not exist or is of the wrong kind");
    }
    next->AddEntity(e);
    events.push_back({e.seq, EventKind::kEntityCreated, e.id, e.action, e.id});
  }
  for (const ObservationInfo& o : data.observations) {
    if (next->action(o.action) == nullptr) {
      return Corrupt(where + ": observation " + std::to_string(o.id) + " names unknown action");
    }
    next->AddObservation(o);
    events.push_back({o.seq, EventKind::kObservationStored, o.id, o.action, 0});
  }
  for (const Descriptor& d : data.descriptors) {
    if (next->entity(d.entity) == nullptr || next->action(d.provenance.action) == nullptr) {
      return Corrupt(where + ": descriptor " + std::to_string(d.id) +
                     " names an entity or action that does not exist");
    }
    next->AddDescriptor(d);
    events.push_back({d.seq, EventKind::kDescriptorPosted, d.id, d.provenance.action, d.entity});
  }
  for (const StatusChange& c : data.status_changes) {
    const Descriptor* d = next->descriptor(c.descriptor);
    if (d == nullptr) {
      return Corrupt(where + ": a status change names unknown descriptor " +
                     std::to_string(c.descriptor));
    }
    events.push_back({c.seq, EventKind::kStatusChanged, c.descriptor, c.action, d->entity});
    next->ChangeStatus(c);
  }
  for (const Decision& d : data.decisions) {
    next->AddDecision(d);
    events.push_back({d.seq, EventKind::kDecisionRecorded, d.id, d.action, d.target});
  }
  std::sort(events.begin(), events.end(),
            [](const Event& a, const Event& b) { return a.seq < b.seq; });
  for (size_t i = 0; i < events.size(); ++i) {
    if (i > 0 && events[i].seq == events[i - 1].seq) {
      return Corrupt(where + ": sequence number " + std::to_string(events[i].seq) +
                     " is used twice");
    }
    next->AddEvent(events[i]);
  }
  Publish(std::move(next));
  return Status::Ok();
}

Status Blackboard::InterruptRunning() {
  std::lock_guard<std::mutex> lock(write_mu_);
  const Snapshot s = snapshot();
  for (size_t id = 1; id <= s->action_count(); ++id) {
    const Action* a = s->action(static_cast<ActionId>(id));
    if (a->state != ActionState::kRunning) continue;
    ActionCommit commit;
    commit.action = *a;
    commit.action.state = ActionState::kInterrupted;
    commit.action.failure = FailureKind::kInterrupted;
    commit.action.reason =
        "the process ended while this action was running; nothing it found was kept";
    commit.action.finished_at = Now();
    commit.action.finished_seq = snapshot()->last_seq() + 1;
    AEX_RETURN_IF_ERROR(store_->CommitAction(commit));
    auto next = WorkingCopy();
    next->UpdateAction(commit.action);
    next->AddEvent(
        {commit.action.finished_seq, EventKind::kActionFinished, a->id, a->id, a->target});
    Publish(std::move(next));
    interrupted_.push_back(a->id);
  }
  return Status::Ok();
}

Result<SessionId> Blackboard::StartSession(const std::string& name,
                                           const std::string& config_json) {
  std::lock_guard<std::mutex> lock(write_mu_);
  if (name.empty()) return InvalidArgument("a session needs a name");
  if (!blackboard::Validate(Value(JsonText{config_json})).ok()) {
    return InvalidArgument("session '" + name + "': its configuration is not valid JSON");
  }
  const Snapshot s = snapshot();
  Session session{static_cast<SessionId>(s->session_count()) + 1, s->last_seq() + 1, name, Now(),
                  config_json};
  AEX_RETURN_IF_ERROR(store_->AddSession(session));
  auto next = WorkingCopy();
  next->AddSession(session);
  next->AddEvent({session.seq, EventKind::kSessionStarted, session.id, 0, 0});
  Publish(std::move(next));
  return session.id;
}

Result<ActionId> Blackboard::BeginAction(const ActionStart& start) {
  std::lock_guard<std::mutex> lock(write_mu_);
  const Snapshot s = snapshot();
  if (start.knowledge_source.empty() || start.sensor.empty()) {
    return InvalidArgument(
        "an action needs a knowledge source and a sensor (\"none\" if it "
        "uses no sensor)");
  }
  if (start.session != 0 && s->session(start.session) == nullptr) {
    return NotFound("session " + std::to_string(start.session) + " does not exist");
  }
  if (start.target != 0 && s->entity(start.target) == nullptr) {
    return NotFound("target entity " + std::to_string(start.target) + " does not exist");
  }
  Action a;
  a.id = static_cast<ActionId>(s->action_count()) + 1;
  a.seq = s->last_seq() + 1;
  a.session = start.session;
  a.knowledge_source = start.knowledge_source;
  a.sensor = start.sensor;
  a.target = start.target;
  a.state = ActionState::kRunning;
  a.started_at = Now();
  AEX_RETURN_IF_ERROR(store_->StartAction(a));
  auto next = WorkingCopy();
  next->AddAction(a);
  next->AddEvent({a.seq, EventKind::kActionStarted, a.id, a.id, a.target});
  Publish(std::move(next));
  return a.id;
}

Status Blackboard::Validate(const State& s, const Action& action, const ActionBatch& batch) const {
  const std::string act =
      "action " + std::to_string(action.id) + " (" + action.knowledge_source + ")";
  if (batch.failed()) {
    if (batch.reason().empty()) {
      return InvalidArgument(act + " failed without a reason; say what went wrong");
    }
    if (batch.failure() == FailureKind::kNone) {
      return InvalidArgument(act + " failed (" + batch.reason() +
                             ") without a failure kind; give one");
    }
    if (!batch.entities().empty() || !batch.posts().empty() || !batch.changes().empty()) {
      return InvalidArgument(act + " failed (" + batch.reason() + ") but carries " +
                             Count(batch.posts().size(), "descriptor", "descriptors") + ", " +
                             Count(batch.entities().size(), "new entity", "new entities") +
                             " and " +
                             Count(batch.changes().size(), "status change", "status changes") +
                             "; a failed run writes none of them");
    }
  }
  if (!std::isfinite(batch.robot_time_s()) || batch.robot_time_s() < 0) {
    return InvalidArgument(act + ": robot time must be a finite number of seconds >= 0");
  }

  // The kind of an entity reference, or an error. `where` names the place, for messages.
  auto kind_of = [&](EntityRef ref, size_t before,
                     const std::function<std::string()>& where) -> Result<EntityKind> {
    if (ref.is_new()) {
      if (ref.new_index() >= before) {
        return InvalidArgument(where() + ": refers to new entity #" +
                               std::to_string(ref.new_index()) +
                               ", which this batch does not "
                               "create before it");
      }
      return batch.entities()[ref.new_index()].kind;
    }
    const Entity* e = s.entity(ref.existing_id());
    if (e == nullptr) {
      return NotFound(where() + ": entity " + std::to_string(ref.existing_id()) +
                      " does not exist");
    }
    return e->kind;
  };

  for (size_t i = 0; i < batch.entities().size(); ++i) {
    const auto& spec = batch.entities()[i];
    auto where = [&] { return act + ", new " + Name(spec.kind) + " '" + spec.label + "'"; };
    const auto want = ParentKind(spec.kind);
    if (!want) {
      if (!spec.parent.is_none()) return InvalidArgument(where() + ": a workspace has no parent");
      continue;
    }
    if (spec.parent.is_none()) {
      return InvalidArgument(where() + ": needs a parent " + Name(*want));
    }
    Result<EntityKind> parent = kind_of(spec.parent, i, where);
    if (!parent.ok()) return parent.status();
    if (*parent != *want) {
      return InvalidArgument(where() + ": its parent must be " + WithArticle(*want) + ", not " +
                             WithArticle(*parent));
    }
  }

  std::set<DescriptorId> touched;
  for (size_t i = 0; i < batch.posts().size(); ++i) {
    const auto& post = batch.posts()[i];
    // Messages are built only when something is wrong: this loop runs per descriptor.
    auto where = [&] { return act + ", descriptor '" + post.name + "'"; };
    const DescriptorSpec* spec = options_.registry.Find(post.name);
    if (spec == nullptr) {
      return InvalidArgument(where() +
                             ": unknown descriptor; expected one registered from the "
                             "rules (e.g. surface.plane)");
    }
    Result<EntityKind> kind = kind_of(post.entity, batch.entities().size(), where);
    if (!kind.ok()) return kind.status();
    if (*kind != spec->level) {
      return InvalidArgument(where() + ": describes " + WithArticle(spec->level) +
                             ", but was posted on " + WithArticle(*kind));
    }
    if (TypeOf(post.value) != spec->type) {
      return InvalidArgument(where() + ": expected a " + std::string(Name(spec->type)) +
                             " value, got a " + Name(TypeOf(post.value)));
    }
    Status valid = blackboard::Validate(post.value);
    if (!valid.ok()) return valid.WithContext(where());
    const Uncertainty& u = post.options.uncertainty;
    if (u.confidence || !u.covariance.empty()) AEX_RETURN_IF_ERROR(CheckUncertainty(u, where()));
    if (post.options.time_s && !std::isfinite(*post.options.time_s)) {
      return InvalidArgument(where() + ": its time is not finite");
    }
    if (!IsLive(post.options.status)) {
      return InvalidArgument(where() + ": a new descriptor is hypothesized or verified, not " +
                             Name(post.options.status));
    }
    if (post.options.supersedes != 0) {
      const Descriptor* old = s.descriptor(post.options.supersedes);
      const std::string which = "descriptor " + std::to_string(post.options.supersedes);
      if (old == nullptr)
        return NotFound(where() + ": supersedes " + which + ", which does not exist");
      if (post.entity.is_new() || old->entity != post.entity.existing_id() ||
          old->name != post.name) {
        return InvalidArgument(where() + ": supersedes " + which + ", which is '" + old->name +
                               "' of entity " + std::to_string(old->entity) +
                               "; an estimate supersedes one of the same name and entity");
      }
      if (!IsLive(old->status)) {
        return FailedPrecondition(where() + ": supersedes " + which + ", which is already " +
                                  Name(old->status));
      }
      if (!touched.insert(old->id).second) {
        return InvalidArgument(where() + ": " + which +
                               " is superseded or changed twice in one action");
      }
    }
  }
  for (const auto& change : batch.changes()) {
    const std::string which = "descriptor " + std::to_string(change.descriptor);
    const Descriptor* d = s.descriptor(change.descriptor);
    if (d == nullptr)
      return NotFound(act + ": status change of " + which + ", which does not exist");
    if (!CanChange(d->status, change.status)) {
      return FailedPrecondition(act + ": " + which + " is " + Name(d->status) +
                                " and cannot become " + Name(change.status) +
                                " (rejected and superseded are final; verified does not go "
                                "back to hypothesized)");
    }
    if (!touched.insert(d->id).second) {
      return InvalidArgument(act + ": " + which + " is superseded or changed twice in one action");
    }
  }
  return Status::Ok();
}

Result<CommitReceipt> Blackboard::Commit(ActionId action_id, ActionBatch batch) {
  std::lock_guard<std::mutex> lock(write_mu_);
  const Snapshot s = snapshot();
  const Action* action = s->action(action_id);
  if (action == nullptr) return NotFound("action " + std::to_string(action_id) + " does not exist");
  if (action->state != ActionState::kRunning) {
    return FailedPrecondition("action " + std::to_string(action_id) + " is not running (it " +
                              Name(action->state) + ")");
  }
  AEX_RETURN_IF_ERROR(Validate(*s, *action, batch));

  const double now = Now();
  Seq seq = s->last_seq();
  ActionCommit commit;
  CommitReceipt receipt;
  std::vector<Event> events;
  events.reserve(batch.entities().size() + batch.observations().size() + 2 * batch.posts().size() +
                 batch.changes().size() + 1);

  std::vector<EntityId> new_ids;
  EntityId next_entity = static_cast<EntityId>(s->entity_count()) + 1;
  auto resolve = [&](EntityRef ref) {
    return ref.is_none() ? 0 : ref.is_new() ? new_ids[ref.new_index()] : ref.existing_id();
  };
  for (const auto& spec : batch.entities()) {
    Entity e;
    e.id = next_entity++;
    e.seq = ++seq;
    e.kind = spec.kind;
    e.parent = resolve(spec.parent);
    e.label =
        spec.label.empty() ? std::string(Name(spec.kind)) + " " + std::to_string(e.id) : spec.label;
    e.action = action_id;
    new_ids.push_back(e.id);
    events.push_back({e.seq, EventKind::kEntityCreated, e.id, action_id, e.id});
    commit.entities.push_back(std::move(e));
  }
  receipt.entities = new_ids;

  ObservationId next_observation = static_cast<ObservationId>(s->observation_count()) + 1;
  for (Observation& o : batch.mutable_observations()) {
    o.info.id = next_observation++;
    o.info.seq = ++seq;
    o.info.action = action_id;
    if (o.info.sensor.empty()) o.info.sensor = action->sensor;
    if (o.info.meta_json.empty()) o.info.meta_json = "{}";
    o.info.size_bytes = static_cast<int64_t>(o.data.size());
    receipt.observations.push_back(o.info.id);
    events.push_back({o.info.seq, EventKind::kObservationStored, o.info.id, action_id, 0});
    commit.observations.push_back(std::move(o));
  }

  DescriptorId next_descriptor = static_cast<DescriptorId>(s->descriptor_count()) + 1;
  commit.descriptors.reserve(batch.posts().size());
  receipt.descriptors.reserve(batch.posts().size());
  for (auto& post : batch.mutable_posts()) {
    Descriptor d;
    d.id = next_descriptor++;
    d.seq = ++seq;
    d.entity = resolve(post.entity);
    d.name = std::move(post.name);
    d.value = std::move(post.value);
    d.status = d.posted_status = post.options.status;
    d.uncertainty = post.options.uncertainty;
    d.provenance = Provenance{action->knowledge_source, action->sensor, action_id};
    d.supersedes = post.options.supersedes;
    d.time_s = post.options.time_s.value_or(batch.robot_time_s());
    d.recorded_at = now;
    receipt.descriptors.push_back(d.id);
    events.push_back({d.seq, EventKind::kDescriptorPosted, d.id, action_id, d.entity});
    if (d.supersedes != 0) {
      StatusChange c{++seq, d.supersedes, DescriptorStatus::kSuperseded, action_id,
                     "superseded by descriptor " + std::to_string(d.id)};
      events.push_back({c.seq, EventKind::kStatusChanged, c.descriptor, action_id, d.entity});
      commit.status_changes.push_back(std::move(c));
    }
    commit.descriptors.push_back(std::move(d));
  }
  for (const auto& change : batch.changes()) {
    StatusChange c{++seq, change.descriptor, change.status, action_id, change.reason};
    events.push_back({c.seq, EventKind::kStatusChanged, c.descriptor, action_id,
                      s->descriptor(change.descriptor)->entity});
    commit.status_changes.push_back(std::move(c));
  }

  commit.action = *action;
  commit.action.state = batch.failed() ? ActionState::kFailed : ActionState::kSucceeded;
  commit.action.failure = batch.failed() ? batch.failure() : FailureKind::kNone;
  commit.action.reason = batch.reason();
  commit.action.finished_at = now;
  commit.action.finished_seq = ++seq;
  commit.action.robot_time_s = batch.robot_time_s();
  commit.action.descriptor_count = static_cast<int64_t>(commit.descriptors.size());
  events.push_back({seq, EventKind::kActionFinished, action_id, action_id, action->target});
  receipt.last_seq = seq;

  AEX_RETURN_IF_ERROR(store_->CommitAction(commit));

  // Stored: now the same change in memory.
  auto next = WorkingCopy();
  for (Entity& e : commit.entities) next->AddEntity(std::move(e));
  for (Observation& o : commit.observations) next->AddObservation(std::move(o.info));
  size_t change = 0;
  for (Descriptor& d : commit.descriptors) {
    const bool supersedes = d.supersedes != 0;
    next->AddDescriptor(std::move(d));
    if (supersedes) next->ChangeStatus(commit.status_changes[change++]);
  }
  for (; change < commit.status_changes.size(); ++change) {
    next->ChangeStatus(commit.status_changes[change]);
  }
  next->UpdateAction(commit.action);
  for (const Event& e : events) next->AddEvent(e);
  Publish(std::move(next));
  return receipt;
}

Result<DecisionId> Blackboard::RecordDecision(Decision decision) {
  std::lock_guard<std::mutex> lock(write_mu_);
  const Snapshot s = snapshot();
  if (decision.chooser != "rules" && decision.chooser != "operator") {
    return InvalidArgument("a decision's chooser is 'rules' or 'operator', not '" +
                           decision.chooser + "'");
  }
  if (decision.session != 0 && s->session(decision.session) == nullptr) {
    return NotFound("session " + std::to_string(decision.session) + " does not exist");
  }
  if (decision.target != 0 && s->entity(decision.target) == nullptr) {
    return NotFound("target entity " + std::to_string(decision.target) + " does not exist");
  }
  if (decision.action != 0 && s->action(decision.action) == nullptr) {
    return NotFound("action " + std::to_string(decision.action) + " does not exist");
  }
  if (!blackboard::Validate(Value(JsonText{decision.explanation_json})).ok()) {
    return InvalidArgument("a decision's explanation must be valid JSON");
  }
  decision.id = static_cast<DecisionId>(s->decision_count()) + 1;
  decision.seq = s->last_seq() + 1;
  decision.decided_at = Now();
  AEX_RETURN_IF_ERROR(store_->AddDecision(decision));
  auto next = WorkingCopy();
  next->AddEvent(
      {decision.seq, EventKind::kDecisionRecorded, decision.id, decision.action, decision.target});
  next->AddDecision(decision);
  Publish(std::move(next));
  return decision.id;
}

}  // namespace aex::blackboard
