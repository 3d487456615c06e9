#include "daemon/sessions.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "base/json_file.h"

namespace aex::daemon {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr const char* kFormat = "aex-sessions/1";
constexpr int kMaxSessions = 100000;
}  // namespace

Result<SessionIndex> SessionIndex::Load(const std::string& state_dir) {
  SessionIndex index;
  index.state_dir_ = state_dir;
  const std::string path = state_dir + "/sessions.json";
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    if (fs::exists(state_dir + "/blackboard.sqlite", ec)) {
      SessionEntry& e = index.Add("session 1", 0);
      e.db = "blackboard.sqlite";
      index.current = e.number;
    }
    return index;
  }
  Result<json> j = ReadJsonFile(path, "session index");
  if (!j.ok()) return j.status();
  const JsonPath top(path);
  AEX_RETURN_IF_ERROR(CheckKeys(top, *j, {"format", "current", "sessions"}, {}));
  if ((*j)["format"] != kFormat)
    return top.At("format").Error(std::string("expected \"") + kFormat + "\"");
  if (!(*j)["sessions"].is_array()) return top.At("sessions").Error("expected an array");
  for (size_t i = 0; i < (*j)["sessions"].size(); ++i) {
    const json& s = (*j)["sessions"][i];
    const JsonPath at = top.At("sessions").At(i);
    AEX_RETURN_IF_ERROR(
        CheckKeys(at, s, {"number", "name", "created_at", "db"}, {"actions", "stop_reason"}));
    SessionEntry e;
    Result<double> number = GetNumber(at, s, "number", 1, kMaxSessions);
    Result<double> created = GetNumber(at, s, "created_at", 0, 1e11);
    Result<std::string> db = GetString(at, s, "db");
    if (!number.ok()) return number.status();
    if (!created.ok()) return created.status();
    if (!db.ok()) return db.status();
    if (!s["name"].is_string()) return at.At("name").Error("expected a string");
    if (db->find("..") != std::string::npos || db->front() == '/')
      return at.At("db").Error("expected a path inside the state directory");
    e.number = static_cast<int>(*number);
    e.name = s["name"].get<std::string>();
    e.created_at = *created;
    e.db = *db;
    if (s.contains("actions")) {
      Result<double> actions = GetNumber(at, s, "actions", 0, 1e9);
      if (!actions.ok()) return actions.status();
      e.actions = static_cast<int>(*actions);
    }
    if (s.contains("stop_reason")) {
      if (!s["stop_reason"].is_string()) return at.At("stop_reason").Error("expected a string");
      e.stop_reason = s["stop_reason"].get<std::string>();
    }
    if (index.Find(e.number) != nullptr) return at.At("number").Error("a number given twice");
    index.sessions_.push_back(e);
  }
  Result<double> current = GetNumber(top, *j, "current", 0, kMaxSessions);
  if (!current.ok()) return current.status();
  index.current = static_cast<int>(*current);
  if (index.current != 0 && index.Find(index.current) == nullptr)
    return top.At("current").Error("expected the number of a listed session");
  return index;
}

Status SessionIndex::Save() const {
  json list = json::array();
  for (const SessionEntry& e : sessions_) {
    list.push_back({{"number", e.number},
                    {"name", e.name},
                    {"created_at", e.created_at},
                    {"db", e.db},
                    {"actions", e.actions},
                    {"stop_reason", e.stop_reason}});
  }
  const std::string path = state_dir_ + "/sessions.json";
  const std::string temporary = path + ".new";
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << json{{"format", kFormat}, {"current", current}, {"sessions", list}}.dump(2) << "\n";
    out.flush();
    if (!out) return IoError(temporary + ": cannot write the session index");
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0)
    return IoError(path + ": cannot replace the session index");
  return Status::Ok();
}

SessionEntry& SessionIndex::Add(const std::string& name, double created_at) {
  int number = 1;
  for (const SessionEntry& e : sessions_) number = std::max(number, e.number + 1);
  SessionEntry e;
  e.number = number;
  e.name = name.empty() ? "session " + std::to_string(number) : name;
  e.created_at = created_at;
  e.db = "sessions/" + std::to_string(number) + ".sqlite";
  sessions_.push_back(e);
  return sessions_.back();
}

SessionEntry* SessionIndex::Find(int number) {
  for (SessionEntry& e : sessions_) {
    if (e.number == number) return &e;
  }
  return nullptr;
}

std::string SessionIndex::DatabasePath(const SessionEntry& e) const {
  return state_dir_ + "/" + e.db;
}

}  // namespace aex::daemon
