// The writes that wait for the store's next transaction, and their record in the lock file.
//
// An action's start and the decision that chose it must outlive a killed process (the next open
// marks the action interrupted and keeps the decision that explains it), but need not be on the
// disk before the action's outcome is. Each used to be a transaction of its own (locks and log
// frames without an fsync): for a small action, more work than its commit. Now the SQLite store
// keeps them in memory, writes them in the next transaction (normally the action's commit, so an
// action is one transaction), and meanwhile records them in the lock file with one write; an
// open after a killed process takes them from there.
//
// A record: the line "aex-pending 1 <bytes> <FNV-1a 64 of the bytes, hex>" and that many bytes
// of JSON. Anything else (an empty file, a record torn by a crash mid-write) decodes to nothing.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "blackboard/records.h"

namespace aex::blackboard {

struct Pending {
  std::vector<Action> actions;  // started, not yet in the database (state running)
  std::vector<Decision> decisions;
  bool empty() const { return actions.empty() && decisions.empty(); }
};

std::string EncodePending(const Pending& pending);
// nullopt for text that is not one whole record.
std::optional<Pending> DecodePending(std::string_view text);

}  // namespace aex::blackboard
