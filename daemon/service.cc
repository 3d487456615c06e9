#include "daemon/service.h"

#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

#include "base/base64.h"
#include "daemon/explore.h"
#include "exploration/report.h"
#include "knowledge_sources/common/png.h"
#include "knowledge_sources/plugin_loader.h"
#include "modeler/mesh_export.h"
#include "modeler/render.h"
#include "scheduler/explanation.h"
#include "schema/migrations.h"

namespace aex::daemon {

namespace {

using namespace aex::blackboard;
using geometry::Vec3;
using nlohmann::json;
namespace fs = std::filesystem;

json Vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

// A named parameter of a type, or an error naming it.
Result<std::string> StringParam(const json& p, const char* key, bool required = true,
                                std::string fallback = "") {
  if (!p.contains(key)) {
    if (required) return InvalidArgument("missing parameter '" + std::string(key) + "'");
    return fallback;
  }
  if (!p[key].is_string()) {
    return InvalidArgument("parameter '" + std::string(key) + "' must be a string, got " +
                           p[key].type_name());
  }
  return p[key].get<std::string>();
}

Result<int64_t> IntParam(const json& p, const char* key, bool required = true,
                         int64_t fallback = 0) {
  if (!p.contains(key)) {
    if (required) return InvalidArgument("missing parameter '" + std::string(key) + "'");
    return fallback;
  }
  if (!p[key].is_number_integer()) {
    return InvalidArgument("parameter '" + std::string(key) + "' must be an integer, got " +
                           Shown(p[key]));
  }
  return p[key].get<int64_t>();
}

Result<double> NumberParam(const json& p, const char* key) {
  if (!p.contains(key)) return InvalidArgument("missing parameter '" + std::string(key) + "'");
  if (!p[key].is_number()) {
    return InvalidArgument("parameter '" + std::string(key) + "' must be a number, got " +
                           Shown(p[key]));
  }
  return p[key].get<double>();
}

// Who and why of a change: the caller names them, the peer is kept with them.
std::pair<std::string, std::string> WhoWhy(const json& p, const CallContext& c) {
  const std::string who =
      p.contains("who") && p["who"].is_string() ? p["who"].get<std::string>() : "operator";
  const std::string why =
      p.contains("why") && p["why"].is_string() ? p["why"].get<std::string>() : "";
  return {who + "@" + c.peer, why};
}

json DescriptorJson(const State& s, const Descriptor& d) {
  return {{"id", d.id},
          {"seq", d.seq},
          {"entity", d.entity},
          {"name", d.name},
          {"value", json::parse(ToJson(d.value))},
          {"status", Name(s.descriptor(d.id)->status)},
          {"knowledge_source", d.provenance.knowledge_source},
          {"sensor", d.provenance.sensor},
          {"action", d.provenance.action},
          {"supersedes", d.supersedes}};
}

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// The processor time of the calling thread (the exploration thread's, asked on it).
double ThreadCpuSeconds() {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// The actions a session of the blackboard ran.
int ActionsOf(const State& s, SessionId session) {
  int actions = 0;
  for (size_t a = 1; a <= s.action_count(); ++a)
    actions += s.action(static_cast<ActionId>(a))->session == session;
  return actions;
}

// 32 hexadecimal digits from the kernel's random source.
Result<std::string> NewToken() {
  std::ifstream random("/dev/urandom", std::ios::binary);
  unsigned char bytes[16];
  if (!random.read(reinterpret_cast<char*>(bytes), sizeof bytes))
    return IoError("cannot read /dev/urandom");
  char hex[33];
  for (int i = 0; i < 16; ++i) std::snprintf(hex + 2 * i, 3, "%02x", bytes[i]);
  return std::string(hex, 32);
}

// The token of state_dir/token, made (readable by the service's user and group only) when
// missing.
Result<std::string> TokenFile(const std::string& state_dir) {
  const std::string path = state_dir + "/token";
  if (std::ifstream in(path); in) {
    std::string token;
    std::getline(in, token);
    if (token.size() >= 16) return token;
    return Corrupt(
        path +
        ": the token file holds no token (16 or more characters); remove it to make a new one");
  }
  Result<std::string> token = NewToken();
  if (!token.ok()) return token.status();
  const mode_t old = ::umask(027);
  {
    std::ofstream out(path);
    out << *token << "\n";
    if (!out) {
      ::umask(old);
      return IoError(path + ": cannot write the token file");
    }
  }
  ::umask(old);
  ::chmod(path.c_str(), 0640);
  return token;
}

}  // namespace

Result<std::unique_ptr<Service>> Service::Start(const ServiceConfig& config) {
  AEX_RETURN_IF_ERROR(CheckConfig(config));
  std::unique_ptr<Service> s(new Service());
  s->config_ = config;
  std::error_code ec;
  fs::create_directories(fs::path(config.state_dir) / "sessions", ec);
  if (ec) return IoError(config.state_dir + ": cannot create the state directory: " + ec.message());
  ::chmod(config.state_dir.c_str(), 0750);
  if (config.token.empty()) {
    Result<std::string> token = TokenFile(config.state_dir);
    if (!token.ok()) return token.status();
    s->token_ = *token;
  } else {
    s->token_ = config.token;
  }
  s->dispatcher_.SetToken(s->token_);
  Result<SessionIndex> index = SessionIndex::Load(config.state_dir);
  if (!index.ok()) return index.status();
  s->index_ = std::move(*index);
  if (s->index_.current == 0) {
    s->index_.current = s->index_.Add("", WallSeconds()).number;
    AEX_RETURN_IF_ERROR(s->index_.Save());
  }
  Result<std::shared_ptr<Active>> active =
      s->Open(s->index_.DatabasePath(*s->index_.Find(s->index_.current)));
  if (!active.ok()) return active.status();
  (*active)->number = s->index_.current;
  s->active_ = std::move(*active);
  s->stop_reason_ = s->engine().resumed_stop();
  s->stop_recorded_ = !s->stop_reason_.empty();
  s->Register();
  s->AfterChange();
  s->Log("info", std::string(s->engine().resumed() ? "resumed" : "started") +
                     " session=" + std::to_string(s->active_->number) +
                     " scene=" + s->cell().name() + " db=" + s->active_->db);
  s->thread_ = std::thread([p = s.get()] { p->Loop(); });
  return s;
}

Result<std::shared_ptr<Service::Active>> Service::Open(const std::string& db_path) const {
  auto a = std::make_shared<Active>();
  Result<std::unique_ptr<SimCell>> cell =
      SimCell::Open(config_.scene_path, config_.rules_dir + "/sensor_profiles.json");
  if (!cell.ok()) return cell.status();
  a->cell = std::move(*cell);
  exploration::EngineOptions options;
  options.rules_dir = config_.rules_dir;
  options.plugin_dir = config_.plugin_dir;
  options.db_path = db_path;
  options.mode = scheduler::Mode::kOperator;
  if (!config_.force_calibration_path.empty()) {
    Result<std::string> calibration = ReadForceCalibration(config_.force_calibration_path);
    if (!calibration.ok()) return calibration.status();
    options.force_calibration_json = *calibration;
  }
  Result<std::unique_ptr<exploration::Engine>> engine =
      exploration::Engine::Open(a->cell.get(), options);
  if (!engine.ok()) return engine.status();
  a->engine = std::move(*engine);
  a->db = db_path;
  return a;
}

std::shared_ptr<const Service::Active> Service::active() const {
  std::lock_guard<std::mutex> lock(active_mu_);
  return active_;
}

void Service::KeepFigures(SessionIndex* index) {
  SessionEntry* e = index->Find(active_->number);
  if (e == nullptr) return;
  e->actions = ActionsOf(*engine().snapshot(), engine().session());
  std::lock_guard<std::mutex> lock(mu_);
  e->stop_reason = stop_reason_;
}

Status Service::MoveTo(SessionIndex next, int number, const std::string& why) {
  const SessionEntry* entry = next.Find(number);
  if (entry == nullptr) return NotFound("no session " + std::to_string(number));
  Result<std::shared_ptr<Active>> opened = Open(next.DatabasePath(*entry));
  if (!opened.ok()) return opened.status();
  (*opened)->number = number;
  // The session left: stopped, on record, its figures kept in the index.
  {
    std::lock_guard<std::mutex> lock(mu_);
    running_ = false;
  }
  if (!stop_recorded_) RecordStop(why);
  KeepFigures(&next);
  next.current = number;
  AEX_RETURN_IF_ERROR(next.Save());
  index_ = std::move(next);
  std::shared_ptr<Active> left;
  {
    std::lock_guard<std::mutex> lock(active_mu_);
    left = std::move(active_);
    active_ = std::move(*opened);
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_reason_ = engine().resumed_stop();
  }
  stop_recorded_ = !engine().resumed_stop().empty();
  Log("info", std::string(engine().resumed() ? "resumed" : "started") +
                  " session=" + std::to_string(number) + " db=" + active_->db + " (left session " +
                  std::to_string(left->number) + ": " + why + ")");
  return Status::Ok();
}

json Service::SessionsJson() {
  SessionIndex now = index_;
  KeepFigures(&now);
  json out = json::array();
  for (const SessionEntry& e : now.sessions()) {
    out.push_back({{"session", e.number},
                   {"name", e.name},
                   {"created_at", e.created_at},
                   {"db", now.DatabasePath(e)},
                   {"actions", e.actions},
                   {"stop_reason", e.stop_reason},
                   {"current", e.number == now.current}});
  }
  return out;
}

Service::~Service() {
  Shutdown("the service stopped");
  if (thread_.joinable()) thread_.join();
}

void Service::Log(const std::string& level, const std::string& message) const {
  std::ostringstream line;
  line << "level=" << level << " msg=\"" << message << "\"\n";
  std::cerr << line.str() << std::flush;
}

void Service::Shutdown(const std::string& why) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_) return;
    stopping_ = true;
    running_ = false;
    shutdown_reason_ = why;
  }
  if (std::shared_ptr<const Active> a = active()) a->engine->Abort("service", why);
  cv_.notify_all();
}

void Service::ReloadRules() {
  std::lock_guard<std::mutex> lock(mu_);
  queue_.push_back([this] {
    const Status s = engine().ReloadRules("signal");
    Log(s.ok() ? "info" : "warning",
        s.ok() ? "rules reloaded"
               : "rules reload refused, the rules in force stay: " + s.message());
  });
  cv_.notify_all();
}

void Service::Loop() {
  while (true) {
    std::function<void()> task;
    bool step = false;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return stopping_ || !queue_.empty() || running_; });
      if (!queue_.empty()) {
        task = std::move(queue_.front());
        queue_.pop_front();
      } else if (stopping_) {
        break;
      } else {
        step = running_;
      }
    }
    if (task) {
      task();
      continue;
    }
    if (!step) continue;
    Result<exploration::StepResult> r = StepOnce();
    if (!r.ok()) {
      RecordStop("the blackboard failed: " + r.status().message());
    } else if (r->kind == exploration::StepResult::Kind::kWaiting) {
      std::lock_guard<std::mutex> lock(mu_);
      running_ = false;  // paused, or the operator's turn
    }
    AfterChange();
  }
  // What was done is committed; the stop is recorded (unless the exploration had stopped on its
  // own since its last step), and the database closes with the engine.
  (void)engine().Settle();
  std::string why;
  {
    std::lock_guard<std::mutex> lock(mu_);
    why = shutdown_reason_;
  }
  if (!stop_recorded_) (void)engine().Stop(why);
  KeepFigures(&index_);
  if (Status saved = index_.Save(); !saved.ok()) Log("warning", saved.message());
  Log("info", "exploration thread ended: " + why);
}

Result<exploration::StepResult> Service::StepOnce(int* settled_before) {
  Result<int> settled = engine().Settle();
  if (!settled.ok()) return settled.status();
  if (settled_before != nullptr) *settled_before = *settled;
  Result<exploration::StepResult> r = engine().Step();
  if (!r.ok()) return r.status();
  if (r->kind == exploration::StepResult::Kind::kRan) {
    stop_recorded_ = false;
    Result<int> after = engine().Settle();
    if (!after.ok()) return after.status();
  }
  if (r->kind == exploration::StepResult::Kind::kStopped) RecordStop(r->stop_reason);
  return r;
}

void Service::RecordStop(const std::string& reason) {
  (void)engine().Settle();
  (void)engine().Stop(reason);
  stop_recorded_ = true;
  Log("info", "exploration stopped: " + reason);
  std::lock_guard<std::mutex> lock(mu_);
  running_ = false;
  stop_reason_ = reason;
}

Result<json> Service::OnExplorationThread(std::function<Result<json>()> task,
                                          std::optional<std::chrono::milliseconds> timeout) {
  auto promise = std::make_shared<std::promise<Result<json>>>();
  std::future<Result<json>> done = promise->get_future();
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_) return Unavailable("the service is stopping");
    queue_.push_back([this, task = std::move(task), promise] {
      Result<json> r = task();
      AfterChange();  // what the task changed is in the status before its caller hears back
      promise->set_value(std::move(r));
    });
  }
  cv_.notify_all();
  if (timeout && done.wait_for(*timeout) != std::future_status::ready) {
    return Unavailable("the exploration thread did not answer within " +
                       std::to_string(timeout->count()) + " ms");
  }
  return done.get();
}

std::string Service::StatusLine() {
  Result<json> s = OnExplorationThread([this]() -> Result<json> { return StatusJson(); },
                                       std::chrono::milliseconds(1000));
  if (!s.ok()) return "";
  std::string line = "session " + std::to_string((*s)["session"].get<int64_t>()) + ", " +
                     (*s)["mode"].get<std::string>() + " mode, " +
                     std::to_string((*s)["actions"].get<int>()) + " actions, " +
                     std::to_string((*s)["objects"].get<size_t>()) + " objects";
  if (!(*s)["stop_reason"].get<std::string>().empty()) {
    line += "; stopped: " + (*s)["stop_reason"].get<std::string>();
  }
  return line;
}

json Service::StatusJson() {
  const Snapshot s = engine().snapshot();
  const scheduler::Controller& c = engine().controller();
  json sensors = json::object();
  for (const auto& [name, st] : c.sensors()) {
    const drivers::Health h = cell().SensorHealth(name);
    sensors[name] = {{"usable", st.usable},
                     {"reason", st.reason},
                     {"health", drivers::Name(h.state)},
                     {"runs", st.runs},
                     {"failures", st.failures}};
  }
  bool running;
  std::string stop;
  {
    std::lock_guard<std::mutex> lock(mu_);
    running = running_;
    stop = stop_reason_;
  }
  return {{"session", active_->number},
          {"name", index_.Find(active_->number)->name},
          {"db", active_->db},
          {"scene", cell().name()},
          {"mode", scheduler::Name(c.mode())},
          {"running", running},
          {"paused", c.paused()},
          {"stop_reason", stop},
          {"actions", c.actions()},
          {"objects", s->EntitiesOfKind(EntityKind::kObject).size()},
          {"last_seq", s->last_seq()},
          {"thread_cpu_s", ThreadCpuSeconds()},
          {"sensors", sensors}};
}

void Service::AfterChange() {
  std::string status = StatusJson().dump();
  {
    std::lock_guard<std::mutex> lock(status_mu_);
    status_ = std::move(status);
  }
  std::function<void()> on_change;
  {
    std::lock_guard<std::mutex> lock(mu_);
    on_change = on_change_;
  }
  if (on_change) on_change();
}

std::vector<std::string> Service::EventLines(CallContext& cursor, size_t max) const {
  std::vector<std::string> out;
  const std::shared_ptr<const Active> a = active();
  if (cursor.subscribed_session != a->number) {
    // The service moved to another session: its events follow from the first.
    out.push_back(
        json{{"jsonrpc", "2.0"},
             {"method", "session"},
             {"params", {{"session", a->number}, {"previous", cursor.subscribed_session}}}}
            .dump());
    cursor.subscribed_session = a->number;
    cursor.subscribed_after = 0;
  }
  for (const Event& e : a->engine->snapshot()->EventsSince(cursor.subscribed_after, max)) {
    // Numbers and a kind's name (letters and '_'): written directly, as every subscriber is
    // sent every event.
    char line[256];
    std::snprintf(line, sizeof line,
                  R"({"jsonrpc":"2.0","method":"event","params":{"session":%d,"seq":%lld,)"
                  R"("kind":"%s","subject":%lld,"action":%lld,"entity":%lld}})",
                  a->number, static_cast<long long>(e.seq), Name(e.kind),
                  static_cast<long long>(e.subject), static_cast<long long>(e.action),
                  static_cast<long long>(e.entity));
    out.emplace_back(line);
    cursor.subscribed_after = e.seq;
  }
  return out;
}

void Service::Register() {
  RpcDispatcher& d = dispatcher_;
  const auto snapshot = [this] { return active()->engine->snapshot(); };
  const auto on_thread = [this](std::function<Result<json>()> task) {
    return OnExplorationThread(std::move(task));
  };

  d.Add("version", false, [](const json&, CallContext&) -> Result<json> {
    return json{{"aexd", "0.1.0"},
                {"protocol", "aex-rpc/1"},
                {"plugin_api", knowledge_sources::kPluginApiVersion},
                {"schema", schema::LatestVersion()}};
  });
  d.AddText("status", false, [this](const json&, CallContext&) -> Result<std::string> {
    std::lock_guard<std::mutex> lock(status_mu_);
    return status_;
  });
  d.Add("sessions.list", false, [this, on_thread](const json&, CallContext&) {
    return on_thread([this]() -> Result<json> { return SessionsJson(); });
  });
  d.Add("sessions.create", true, [this, on_thread](const json& p, CallContext& c) -> Result<json> {
    Result<std::string> name = StringParam(p, "name", false);
    if (!name.ok()) return name.status();
    if (name->size() > 200)
      return InvalidArgument("parameter 'name': expected 200 characters or fewer");
    const auto [who, why] = WhoWhy(p, c);
    return on_thread([this, name = *name, who = who, why = why]() -> Result<json> {
      SessionIndex next = index_;
      const int number = next.Add(name, WallSeconds()).number;
      AEX_RETURN_IF_ERROR(MoveTo(std::move(next), number,
                                 "left for the new session " + std::to_string(number) + " by " +
                                     who + (why.empty() ? "" : ": " + why)));
      return StatusJson();
    });
  });
  d.Add("sessions.resume", true, [this, on_thread](const json& p, CallContext& c) -> Result<json> {
    Result<int64_t> number = IntParam(p, "session");
    if (!number.ok()) return number.status();
    const auto [who, why] = WhoWhy(p, c);
    return on_thread([this, number = *number, who = who, why = why]() -> Result<json> {
      if (index_.Find(static_cast<int>(number)) == nullptr || number > INT32_MAX) {
        return NotFound("no session " + std::to_string(number) + " in " + config_.state_dir +
                        " (aex sessions lists them)");
      }
      if (number != active_->number) {
        AEX_RETURN_IF_ERROR(MoveTo(index_, static_cast<int>(number),
                                   "left for session " + std::to_string(number) + " by " + who +
                                       (why.empty() ? "" : ": " + why)));
      }
      return StatusJson();
    });
  });
  d.AddText("objects", false, [this](const json&, CallContext&) -> Result<std::string> {
    // The blackboard at one sequence number never changes: the answer is kept for it.
    const std::shared_ptr<const Active> a = active();
    const Snapshot s = a->engine->snapshot();
    {
      std::lock_guard<std::mutex> lock(objects_mu_);
      if (objects_at_ == std::make_pair(a->number, s->last_seq())) return objects_;
    }
    json out = json::array();
    for (EntityId o : s->EntitiesOfKind(EntityKind::kObject)) {
      json obj = {{"id", o}, {"label", s->entity(o)->label}};
      const Descriptor* category = s->Current(o, "object.category");
      obj["category"] = category ? std::get<std::string>(category->value) : "unknown";
      const Descriptor* p = s->Current(o, "object.position");
      obj["position"] = p ? Vec(std::get<Vec3>(p->value)) : json(nullptr);
      obj["features"] = nullptr;
      if (const Descriptor* m = s->Current(o, "object.model")) {
        obj["features"] = json::parse(std::get<JsonText>(m->value).text)["features"];
      }
      int surfaces = 0, verified = 0;
      for (EntityId sf : s->Children(o, EntityKind::kSurface)) {
        if (const Descriptor* plane = s->Current(sf, "surface.plane")) {
          ++surfaces;
          verified += plane->status == DescriptorStatus::kVerified;
        }
      }
      obj["surfaces_sensed"] = surfaces;
      obj["surfaces_verified"] = verified;
      out.push_back(obj);
    }
    std::string text = out.dump();
    std::lock_guard<std::mutex> lock(objects_mu_);
    objects_at_ = {a->number, s->last_seq()};
    objects_ = text;
    return text;
  });
  d.Add("entity.get", false, [snapshot](const json& p, CallContext&) -> Result<json> {
    Result<int64_t> id = IntParam(p, "id");
    if (!id.ok()) return id.status();
    const Snapshot s = snapshot();
    const Entity* e = s->entity(*id);
    if (e == nullptr) return NotFound("no entity " + std::to_string(*id) + " on the blackboard");
    json descriptors = json::array();
    for (const Descriptor* x : s->Descriptors(e->id, /*live_only=*/false))
      descriptors.push_back(DescriptorJson(*s, *x));
    json children = json::array();
    for (EntityId c : s->Children(e->id)) children.push_back(c);
    return json{{"id", e->id},         {"kind", Name(e->kind)}, {"parent", e->parent},
                {"label", e->label},   {"action", e->action},   {"descriptors", descriptors},
                {"children", children}};
  });
  d.Add("descriptors.query", false, [snapshot](const json& p, CallContext&) -> Result<json> {
    Result<std::string> name = StringParam(p, "name", false);
    Result<std::string> status = StringParam(p, "status", false);
    Result<int64_t> entity = IntParam(p, "entity", false);
    Result<int64_t> limit = IntParam(p, "limit", false, 1000);
    for (const Status& st : {name.status(), status.status(), entity.status(), limit.status()}) {
      if (!st.ok()) return st;
    }
    if (!status->empty() && !ParseDescriptorStatus(*status)) {
      return InvalidArgument(
          "parameter 'status': expected hypothesized, verified, rejected or superseded");
    }
    const Snapshot s = snapshot();
    json out = json::array();
    for (size_t i = 1; i <= s->descriptor_count() && static_cast<int64_t>(out.size()) < *limit;
         ++i) {
      const Descriptor* x = s->descriptor(static_cast<DescriptorId>(i));
      if (!name->empty() && x->name != *name) continue;
      if (*entity != 0 && x->entity != *entity) continue;
      if (!status->empty() && Name(x->status) != *status) continue;
      out.push_back(DescriptorJson(*s, *x));
    }
    return out;
  });
  d.Add("events.since", false, [snapshot](const json& p, CallContext&) -> Result<json> {
    Result<int64_t> seq = IntParam(p, "seq", false, 0);
    Result<int64_t> max = IntParam(p, "max", false, 1000);
    if (!seq.ok()) return seq.status();
    if (!max.ok()) return max.status();
    if (*max < 1 || *max > 100000) return InvalidArgument("parameter 'max': expected 1 to 100000");
    const Snapshot s = snapshot();
    json out = json::array();
    for (const Event& e : s->EventsSince(*seq, static_cast<size_t>(*max))) {
      out.push_back({{"seq", e.seq},
                     {"kind", Name(e.kind)},
                     {"subject", e.subject},
                     {"action", e.action},
                     {"entity", e.entity}});
    }
    return json{{"events", out}, {"last_seq", s->last_seq()}};
  });
  d.Add("subscribe", false, [this](const json& p, CallContext& c) -> Result<json> {
    Result<int64_t> seq = IntParam(p, "seq", false, 0);
    Result<int64_t> session = IntParam(p, "session", false, 0);
    if (!seq.ok()) return seq.status();
    if (!session.ok()) return session.status();
    if (*seq < 0)
      return InvalidArgument("parameter 'seq': expected 0 or a sequence number seen before");
    const std::shared_ptr<const Active> a = active();
    // A cursor of another session (one the service has left since) starts with a "session"
    // notification and the current session's events from the first.
    c.subscribed_session = *session == 0 ? a->number : *session;
    c.subscribed_after = *seq;
    return json{{"subscribed", true},
                {"session", a->number},
                {"after", *seq},
                {"last_seq", a->engine->snapshot()->last_seq()}};
  });
  d.Add("unsubscribe", false, [](const json&, CallContext& c) -> Result<json> {
    c.subscribed_after = -1;
    return json{{"subscribed", false}};
  });
  d.Add("agenda", false, [this, on_thread](const json&, CallContext&) {
    return on_thread([this]() -> Result<json> {
      const scheduler::Agenda agenda = engine().Offer();
      json activations = json::array(), excluded = json::array();
      for (const scheduler::Activation& a : agenda.activations)
        activations.push_back(scheduler::ActivationJson(a));
      for (const scheduler::Excluded& e : agenda.excluded) {
        excluded.push_back({{"knowledge_source", e.candidate.knowledge_source},
                            {"target", e.candidate.target},
                            {"reason", e.reason}});
      }
      return json{{"activations", activations}, {"excluded", excluded}};
    });
  });
  d.Add("control.step", true, [this, on_thread](const json&, CallContext&) {
    return on_thread([this]() -> Result<json> {
      int settled = 0;
      Result<exploration::StepResult> r = StepOnce(&settled);
      if (!r.ok()) return r.status();
      json out = {{"settled", settled},
                  {"kind", r->kind == exploration::StepResult::Kind::kRan       ? "ran"
                           : r->kind == exploration::StepResult::Kind::kRecheck ? "recheck"
                           : r->kind == exploration::StepResult::Kind::kWaiting ? "waiting"
                                                                                : "stopped"}};
      if (r->activation) out["activation"] = scheduler::ActivationJson(*r->activation);
      if (r->kind == exploration::StepResult::Kind::kRan) {
        out["action"] = r->action;
        out["chooser"] = r->chooser;
        out["failed"] = r->outcome.failed;
        out["failure"] = Name(r->outcome.failure);
        out["reason"] = r->outcome.reason;
      }
      if (!r->why.empty()) out["why"] = r->why;
      if (r->kind == exploration::StepResult::Kind::kStopped) out["stop_reason"] = r->stop_reason;
      return out;
    });
  });
  d.Add("control.run", true, [this, on_thread](const json& p, CallContext& c) {
    const auto [who, why] = WhoWhy(p, c);
    return on_thread([this, who = who, why = why]() -> Result<json> {
      engine().controller().SetMode(scheduler::Mode::kAuto, who, why);
      engine().controller().Resume(who, why);
      std::lock_guard<std::mutex> lock(mu_);
      running_ = true;
      stop_reason_.clear();
      return json{{"running", true}};
    });
  });
  d.Add("control.pause", true, [this, on_thread](const json& p, CallContext& c) {
    const auto [who, why] = WhoWhy(p, c);
    return on_thread([this, who = who, why = why]() -> Result<json> {
      engine().controller().Pause(who, why);
      std::lock_guard<std::mutex> lock(mu_);
      running_ = false;
      return json{{"paused", true}};
    });
  });
  d.Add("control.mode", true, [this, on_thread](const json& p, CallContext& c) -> Result<json> {
    Result<std::string> mode = StringParam(p, "mode");
    if (!mode.ok()) return mode.status();
    const std::optional<scheduler::Mode> m = scheduler::ParseMode(*mode);
    if (!m)
      return InvalidArgument("parameter 'mode': expected auto, operator or step, got '" + *mode +
                             "'");
    const auto [who, why] = WhoWhy(p, c);
    return on_thread([this, m = *m, who = who, why = why]() -> Result<json> {
      engine().controller().SetMode(m, who, why);
      return json{{"mode", scheduler::Name(m)}};
    });
  });
  d.Add("control.choose", true, [this, on_thread](const json& p, CallContext& c) -> Result<json> {
    Result<std::string> ks = StringParam(p, "knowledge_source");
    Result<int64_t> target = IntParam(p, "target");
    if (!ks.ok()) return ks.status();
    if (!target.ok()) return target.status();
    const auto [who, why] = WhoWhy(p, c);
    if (why.empty()) return InvalidArgument("parameter 'why': say why this activation comes next");
    return on_thread([this, ks = *ks, target = *target, who = who, why = why]() -> Result<json> {
      if (engine().plugins().Find(ks) == nullptr)
        return NotFound("no knowledge source '" + ks + "'");
      AEX_RETURN_IF_ERROR(engine().Choose(ks, target, who, why));
      return json{{"chosen", {{"knowledge_source", ks}, {"target", target}}}};
    });
  });
  d.Add("control.abort", true, [this](const json& p, CallContext& c) -> Result<json> {
    const auto [who, why] = WhoWhy(p, c);
    active()->engine->Abort(who, why.empty() ? "aborted" : why);
    return json{{"aborted", true}};
  });
  d.Add("overrides.list", false, [this, on_thread](const json&, CallContext&) {
    return on_thread([this]() -> Result<json> {
      json out = json::array();
      for (const scheduler::Override& o : engine().controller().overrides()) {
        out.push_back({{"who", o.who}, {"why", o.why}, {"what", o.what}, {"at", o.at}});
      }
      return out;
    });
  });
  d.Add("sensors.list", false, [this, on_thread](const json&, CallContext&) {
    return on_thread([this]() -> Result<json> { return StatusJson()["sensors"]; });
  });
  for (const bool enable : {false, true}) {
    d.Add(enable ? "sensors.enable" : "sensors.disable", true,
          [this, on_thread, enable](const json& p, CallContext& c) -> Result<json> {
            Result<std::string> sensor = StringParam(p, "sensor");
            if (!sensor.ok()) return sensor.status();
            const auto [who, why] = WhoWhy(p, c);
            return on_thread(
                [this, enable, sensor = *sensor, who = who, why = why]() -> Result<json> {
                  AEX_RETURN_IF_ERROR(engine().controller().BanSensor(sensor, !enable, who, why));
                  return json{{"sensor", sensor}, {"enabled", enable}};
                });
          });
  }
  d.Add("sensors.prefer", true, [this, on_thread](const json& p, CallContext& c) -> Result<json> {
    Result<std::string> sensor = StringParam(p, "sensor");
    Result<double> factor = NumberParam(p, "factor");
    if (!sensor.ok()) return sensor.status();
    if (!factor.ok()) return factor.status();
    const auto [who, why] = WhoWhy(p, c);
    return on_thread([this, sensor = *sensor, f = *factor, who = who, why = why]() -> Result<json> {
      AEX_RETURN_IF_ERROR(engine().controller().PreferSensor(sensor, f, who, why));
      return json{{"sensor", sensor}, {"factor", f}};
    });
  });
  for (const bool enable : {false, true}) {
    d.Add(enable ? "sources.enable" : "sources.disable", true,
          [this, on_thread, enable](const json& p, CallContext& c) -> Result<json> {
            Result<std::string> ks = StringParam(p, "knowledge_source");
            if (!ks.ok()) return ks.status();
            const auto [who, why] = WhoWhy(p, c);
            return on_thread([this, enable, ks = *ks, who = who, why = why]() -> Result<json> {
              if (engine().plugins().Find(ks) == nullptr)
                return NotFound("no knowledge source '" + ks + "'");
              AEX_RETURN_IF_ERROR(engine().controller().DisableSource(ks, !enable, who, why));
              return json{{"knowledge_source", ks}, {"enabled", enable}};
            });
          });
  }
  d.Add("rules.weight", true, [this, on_thread](const json& p, CallContext& c) -> Result<json> {
    Result<std::string> rule = StringParam(p, "rule");
    Result<double> factor = NumberParam(p, "factor");
    if (!rule.ok()) return rule.status();
    if (!factor.ok()) return factor.status();
    const auto [who, why] = WhoWhy(p, c);
    if (why.empty()) return InvalidArgument("parameter 'why': say why the rule weighs so");
    return on_thread([this, rule = *rule, f = *factor, who = who, why = why]() -> Result<json> {
      AEX_RETURN_IF_ERROR(engine().controller().SetRuleWeight(rule, f, who, why));
      return json{{"rule", rule}, {"factor", f}};
    });
  });
  d.Add("rules.get", false, [this](const json&, CallContext&) -> Result<json> {
    const std::shared_ptr<const Active> a = active();
    const rules::Rulebook& r = a->engine->rules();  // immutable once loaded
    json sensors = json::array(), extractions = json::array();
    for (const rules::SensorRule& s : r.sensors())
      sensors.push_back({{"name", s.name}, {"title", s.title}});
    for (const rules::Extraction& e : r.extractions()) {
      extractions.push_back({{"descriptor", e.descriptor},
                             {"sensor", e.sensor},
                             {"cost", e.cost},
                             {"reliability", e.reliability},
                             {"accuracy", e.accuracy},
                             {"complexity_s", e.complexity_s}});
    }
    return json{{"sensors", sensors}, {"extractions", extractions}};
  });
  d.Add("rules.reload", true, [this, on_thread](const json& p, CallContext& c) {
    const auto [who, why] = WhoWhy(p, c);
    return on_thread([this, who = who]() -> Result<json> {
      AEX_RETURN_IF_ERROR(engine().ReloadRules(who));
      return json{{"reloaded", true}};
    });
  });
  d.Add("model.get", false, [snapshot](const json& p, CallContext&) -> Result<json> {
    Result<int64_t> id = IntParam(p, "object");
    if (!id.ok()) return id.status();
    const Snapshot s = snapshot();
    if (s->entity(*id) == nullptr || s->entity(*id)->kind != EntityKind::kObject) {
      return NotFound("entity " + std::to_string(*id) + " is not an object on the blackboard");
    }
    const Descriptor* m = s->Current(*id, "object.model");
    if (m == nullptr) return NotFound("object " + std::to_string(*id) + " has no model yet");
    return json::parse(std::get<JsonText>(m->value).text);
  });
  d.Add("model.export", true, [this, snapshot](const json& p, CallContext&) -> Result<json> {
    Result<int64_t> id = IntParam(p, "object");
    Result<std::string> format = StringParam(p, "format", false, "obj");
    Result<std::string> file = StringParam(p, "file", false);
    for (const Status& st : {id.status(), format.status(), file.status()}) {
      if (!st.ok()) return st;
    }
    if (*format != "obj" && *format != "ply" && *format != "stl") {
      return InvalidArgument("parameter 'format': expected obj, ply or stl, got '" + *format + "'");
    }
    Result<geometry::Polyhedron> model = exploration::StoredModel(*snapshot(), *id);
    if (!model.ok()) return model.status();
    const std::string name = "object-" + std::to_string(*id);
    const std::string text = *format == "obj"   ? modeler::ToObj(*model, name)
                             : *format == "ply" ? modeler::ToPly(*model)
                                                : modeler::ToStl(*model, name);
    json out = {{"format", *format}, {"text", text}};
    if (!file->empty()) {
      // Confined to state_dir/exports: a plain file name, nothing that climbs out.
      if (file->find('/') != std::string::npos || *file == "." || *file == ".." ||
          file->size() > 128) {
        return InvalidArgument(
            "parameter 'file': expected a plain file name (written under the state directory's "
            "exports/), got '" +
            *file + "'");
      }
      const fs::path dir = fs::path(config_.state_dir) / "exports";
      std::error_code ec;
      fs::create_directories(dir, ec);
      std::ofstream f(dir / *file);
      f << text;
      if (!f) return IoError((dir / *file).string() + ": cannot write the export");
      out["path"] = (dir / *file).string();
    }
    return out;
  });
  d.Add("model.picture", false, [snapshot](const json& p, CallContext&) -> Result<json> {
    Result<int64_t> id = IntParam(p, "object");
    if (!id.ok()) return id.status();
    Result<geometry::Polyhedron> model = exploration::StoredModel(*snapshot(), *id);
    if (!model.ok()) return model.status();
    const modeler::View view;
    const std::vector<uint8_t> png = knowledge_sources::EncodePngGrey(
        modeler::RenderGrey(*model, view), view.width, view.height);
    return json{{"width", view.width}, {"height", view.height}, {"png_base64", EncodeBase64(png)}};
  });
  d.Add("imprint.get", false, [snapshot](const json& p, CallContext&) -> Result<json> {
    Result<int64_t> id = IntParam(p, "object");
    if (!id.ok()) return id.status();
    const Snapshot s = snapshot();
    const Descriptor* m = s->entity(*id) != nullptr ? s->Current(*id, "object.imprint") : nullptr;
    if (m == nullptr)
      return NotFound("object " + std::to_string(*id) + " has no composite imprint");
    return json::parse(std::get<JsonText>(m->value).text);
  });
  d.Add("report", false, [this](const json&, CallContext&) -> Result<json> {
    const std::shared_ptr<const Active> a = active();
    Result<std::string> r =
        exploration::BuildReport(*a->engine->snapshot(), a->engine->session(), a->cell->truth());
    if (!r.ok()) return r.status();
    return json::parse(*r);
  });
}

}  // namespace aex::daemon
