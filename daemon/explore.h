// `aexd explore`: a one-shot exploration of a simulated scene in one process, no network:
// the plugins' knowledge sources offer their activations, the scheduler's controller chooses
// (auto mode, or a fixed order replayed as the operator of experiment 7 did), the chosen one
// runs and commits one action, the data integration re-models the touched object, and the
// loop goes on until a stop reason; then the report of spec/report.md is written.
#pragma once

#include <string>
#include <vector>

#include "base/status.h"

namespace aex::daemon {

struct ExploreOptions {
  std::string scene_path;
  std::string rules_dir;
  std::string plugin_dir;
  std::string mode = "auto";
  std::string order_path;               // a fixed sequence of steps (aex-order/1), or empty
  std::vector<std::string> disabled;    // sensors not to use
  std::string db_path;                  // the blackboard's database; empty: in memory
};

struct ExploreResult {
  std::string report_json;  // aex-report/1
  std::string summary;      // for the operator: each decision and the stop reason
};

// Errors: a scene, rules, order or plugin directory that cannot be read, an unknown sensor or
// mode, each named.
Result<ExploreResult> Explore(const ExploreOptions& options);

}  // namespace aex::daemon
