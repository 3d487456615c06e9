// SessionIndex: the explorations a service's state directory holds, one blackboard database
// each (state_dir/sessions/N.sqlite), listed in state_dir/sessions.json with the one the
// service works on:
//
//   {"format": "aex-sessions/1", "current": 2,
//    "sessions": [{"number": 1, "name": "first try", "created_at": 1797000000.0,
//                  "db": "sessions/1.sqlite", "actions": 41, "stop_reason": "..."}, ...]}
//
// `actions` and `stop_reason` are what the session had when the service last left it (the
// current one's come from its blackboard). Saved by writing a new file and renaming it over the
// old, so a crash leaves one or the other. A state directory of an older aexd (a lone
// blackboard.sqlite) is read as one session on that file. Values; thread-compatible.
#pragma once

#include <string>
#include <vector>

#include "base/status.h"

namespace aex::daemon {

struct SessionEntry {
  int number = 0;
  std::string name;
  double created_at = 0;  // seconds since 1970
  std::string db;         // relative to the state directory
  int actions = 0;
  std::string stop_reason;
};

class SessionIndex {
 public:
  // Reads state_dir/sessions.json; none there: an empty index (or the older layout's one
  // session). Errors: a file that is not such an index, naming the key.
  static Result<SessionIndex> Load(const std::string& state_dir);
  // Writes it (atomically). Errors: the directory cannot be written.
  Status Save() const;

  // A new session, numbered after the others, on a database of its own; not yet current.
  SessionEntry& Add(const std::string& name, double created_at);
  SessionEntry* Find(int number);
  const std::vector<SessionEntry>& sessions() const { return sessions_; }
  // The absolute path of a session's database.
  std::string DatabasePath(const SessionEntry& e) const;

  int current = 0;  // 0: none yet

 private:
  std::string state_dir_;
  std::vector<SessionEntry> sessions_;
};

}  // namespace aex::daemon
