// `aexd explore`: a one-shot exploration of a simulated scene in one process, no network:
// the plugins' knowledge sources offer their activations, the scheduler's controller chooses
// (auto mode, or a fixed order replayed as the operator of experiment 7 did), the chosen one
// runs and commits one action, the data integration re-models the touched object, and the
// loop goes on until a stop reason; then the report of docs/report-format.md is written.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "base/status.h"

namespace aex::blackboard {
class Blackboard;
}
namespace aex::drivers {
class Arm;
}
namespace aex::scheduler {
class Controller;
struct Activation;
}  // namespace aex::scheduler

namespace aex::daemon {

// The way in for requests made while an exploration runs — an operator's overrides, a rules
// reload, an abort. The hook is called before each decision (chosen == nullptr) and again
// between choosing an activation and running it (chosen set); what it changes there is seen by
// the check made just before the run, so a choice it invalidates is not run and the
// controller decides again. To abort the action about to run (or running: Stop is safe from
// another thread), call controller->Abort and arm->Stop: the knowledge source's next motion is
// refused, its action fails "aborted: ...", and the exploration stops with the abort's reason.
struct Intervention {
  scheduler::Controller* controller = nullptr;
  drivers::Arm* arm = nullptr;
  int actions = 0;                                // knowledge-source actions run so far
  const scheduler::Activation* chosen = nullptr;  // in the second call
  bool reload = false;  // set it: rules/scheduling.json is loaded again before deciding
};

struct ExploreOptions {
  std::string scene_path;
  std::string rules_dir;
  std::string plugin_dir;
  std::string mode = "auto";
  std::string order_path;             // a fixed sequence of steps (aex-order/1), or empty
  std::vector<std::string> disabled;  // sensors not to use
  std::string db_path;                // the blackboard's database; empty: in memory
  // Scheduling rules given an operator's weight before the first decision (a weight lifts a
  // rule's exclusion: {"calibrate-on-request", 1} lets the wrist's calibration run).
  std::vector<std::pair<std::string, double>> rule_weights;
  // A calibration file of the wrist (aexd calibrate force --out), carried into this cell.
  std::string force_calibration_path;
  std::function<void(Intervention&)> intervene;  // may be empty
};

struct ExploreResult {
  std::string report_json;  // aex-report/1
  std::string summary;      // for the operator: each decision and the stop reason
  // The wrist's calibration the blackboard holds at the end (a calibration file's text, as
  // `aexd calibrate force --out` writes it), or empty.
  std::string force_calibration_json;
};

// Errors: a scene, rules, order, plugin directory or calibration file that cannot be read, an
// unknown sensor or mode, each named.
Result<ExploreResult> Explore(const ExploreOptions& options);

// `aexd calibrate force`: explores the scene (a calibration fixture: scenes/calibration-
// force.json) with the wrist's calibration let run, and gives the report; CalibrationTable
// prints its "force_calibration" as the reference's Table 4.3. Errors: Explore's, and a
// calibration that was not made (with the failure the action gave).
Result<ExploreResult> CalibrateForce(ExploreOptions options);
std::string CalibrationTable(const std::string& report_json);

// A blackboard database with the rules' descriptors registered (`aexd report`, `show`, and
// the evidence reading an exploration's database afterwards). Errors: rules that do not load, a
// database that cannot be opened (or, without `create`, does not exist).
Result<std::unique_ptr<blackboard::Blackboard>> OpenBlackboard(const std::string& db,
                                                               const std::string& rules_dir,
                                                               bool create);

// A force calibration file (aex-force-calibration/1), checked; its JSON text. Errors name the
// file and the key that is wrong.
Result<std::string> ReadForceCalibration(const std::string& path);

}  // namespace aex::daemon
