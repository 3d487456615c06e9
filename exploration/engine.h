// Engine: the exploration loop every front end shares (`aexd explore`, the service, tests).
// It holds the blackboard, the rules, the controller and the knowledge sources (the plugins'
// and the data integration), and drives a Cell's devices through them one step at a time:
//
//   Offer()  — the agenda as it would be rated now, with ratings and contributions;
//   Choose() — an operator's choice (with who and why), run at the next step;
//   Step()   — one decision (the data integration when evidence changed, else the operator's
//              choice, else in auto and step mode the best activation), the check just
//              before the run, the run and its commit as one action, the outcome recorded
//              with the controller, the devices' health polled;
//   Stop()   — the end of this run with its reason, recorded on the blackboard.
//
// Every change is an event on the blackboard. Opening a database that holds a session of
// this cell resumes it where it stopped: the workspace is not posted again, the controller
// learns the failures of the actions already run (so none that was given up is tried again),
// committed actions are not repeated (what they found is on the blackboard) and an
// interrupted one is redone (the blackboard marked it interrupted; nothing it found was kept).
//
// Threads: one exploration thread calls everything except Abort(), snapshot() and the
// read-only accessors marked so, which are safe from any thread.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "base/status.h"
#include "blackboard/blackboard.h"
#include "exploration/cell.h"
#include "knowledge_sources/plugin_loader.h"
#include "rules/rulebook.h"
#include "rules/scheduling_policy.h"
#include "scheduler/controller.h"

namespace aex::exploration {

struct EngineOptions {
  std::string rules_dir;   // rules/: sensors, descriptors, costs, scheduling
  std::string plugin_dir;  // the knowledge-source plugins
  std::string db_path;     // the blackboard's database; empty: in memory
  scheduler::Mode mode = scheduler::Mode::kAuto;
  // Sensors not to use, each with why ("disabled on the command line").
  std::vector<std::pair<std::string, std::string>> disabled;
  // A calibration made elsewhere (aex-force-calibration/1 JSON, checked by the caller), posted
  // on the workspace when a session starts: the wrist's calibration carried into this cell.
  std::string force_calibration_json;
};

// What one Step() did.
struct StepResult {
  enum class Kind {
    kRan,      // an activation ran and its action was committed
    kRecheck,  // the chosen activation no longer held just before the run; decide again
    kWaiting,  // nothing to run until the operator chooses (operator mode, or paused)
    kStopped,  // the exploration is over: stop_reason says why
  };
  Kind kind = Kind::kStopped;
  std::optional<scheduler::Activation> activation;  // kRan, kRecheck
  std::string chooser;                              // "rules" or "operator"
  blackboard::ActionId action = 0;                  // kRan
  scheduler::Outcome outcome;                       // kRan
  std::string stop_reason;                          // kStopped
  std::string why;                                  // kRecheck, kWaiting
};

class Engine {
 public:
  // Loads the rules and plugins, opens the blackboard and resumes this cell's session there or
  // starts one (posting the cell's workspace). Errors name what is wrong: rules or plugins that
  // do not load, an unknown sensor to disable, a database that cannot be opened, or one that
  // holds the exploration of another cell.
  static Result<std::unique_ptr<Engine>> Open(Cell* cell, const EngineOptions& options);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  // The agenda now.
  scheduler::Agenda Offer() const;
  // The operator's choice for the next step. Errors: an empty name.
  Status Choose(const std::string& knowledge_source, blackboard::EntityId target,
                const std::string& who, const std::string& why);
  // One step (see the top). Errors: only the blackboard's (a database that cannot be written);
  // a knowledge source's failure, or its exception, is the action's failure, not an error.
  Result<StepResult> Step();
  // Runs only the data integrations that are due (used when a fixed order ends). Returns how
  // many ran.
  Result<int> Settle();
  // Records that this run of the session ended, with why, the sensors that were degraded, the
  // rules reloads and the processor time spent; the report reads it back. `mode` names how it
  // was driven in the report ("auto", "order", ...); empty: the controller's mode.
  Status Stop(const std::string& reason, const std::string& mode = "");

  // Rules/scheduling.json loaded again; a file with a mistake is refused with why and the rules
  // in force stay. Exploration thread.
  Status ReloadRules(const std::string& who);
  // Safe from any thread and from a signal handler's thread: the arm stops at once (the running
  // action fails "aborted"), and the next step stops "aborted by the operator: who: why".
  void Abort(const std::string& who, const std::string& why);
  // The sensors' health as the devices report it, given to the controller. Step() does it after
  // each action.
  void PollHealth();
  // Called by Step() between choosing an activation (not a settling one) and the check just
  // before its run, on the exploration thread: what it changes (an override, an abort) is seen
  // by that check. May be empty.
  void set_before_run(std::function<void(const scheduler::Activation&)> hook) {
    before_run_ = std::move(hook);
  }

  // Safe from any thread.
  blackboard::Snapshot snapshot() const { return bb_->snapshot(); }
  blackboard::SessionId session() const { return session_; }
  bool resumed() const { return resumed_; }
  // A resumed session that had stopped and run nothing since: why it stopped ("" otherwise).
  const std::string& resumed_stop() const { return resumed_stop_; }

  // Exploration thread only.
  scheduler::Controller& controller() { return *controller_; }
  const scheduler::Controller& controller() const { return *controller_; }
  blackboard::Blackboard& blackboard() { return *bb_; }
  const rules::Rulebook& rules() const { return *rules_; }
  const knowledge_sources::PluginRegistry& plugins() const { return registry_; }
  Cell& cell() { return *cell_; }
  // A line per decision and outcome, for the operator.
  const std::vector<std::string>& log() const { return log_; }
  // The rules reloads of this run: {"after_actions": N, "ok": bool, "error": TEXT}, as JSON text.
  const std::vector<std::string>& reloads() const { return reloads_; }

 private:
  Engine() = default;
  Status StartOrResume();
  std::vector<scheduler::Candidate> Offered(const blackboard::State& state) const;
  knowledge_sources::KnowledgeSource* Source(const std::string& name) const;
  // Runs the activation on `state` and commits it as one action: the knowledge source's batch,
  // or, when the blackboard refuses the batch or the source throws, the failure.
  Result<StepResult> RunAndCommit(const scheduler::Activation& a, const scheduler::Choice& choice,
                                  const blackboard::Snapshot& state);
  void ApplyAbort();

  Cell* cell_ = nullptr;
  EngineOptions options_;
  std::unique_ptr<rules::Rulebook> rules_;
  std::unique_ptr<blackboard::Blackboard> bb_;
  knowledge_sources::PluginRegistry registry_;
  std::unique_ptr<knowledge_sources::KnowledgeSource> integration_;
  std::unique_ptr<scheduler::Controller> controller_;
  blackboard::SessionId session_ = 0;
  bool resumed_ = false;
  std::string resumed_stop_;
  double cpu_start_s_ = 0;
  std::vector<std::string> log_;
  std::vector<std::string> reloads_;
  std::function<void(const scheduler::Activation&)> before_run_;

  std::atomic<bool> abort_requested_{false};
  std::mutex abort_mu_;
  std::string abort_who_, abort_why_;  // guarded by abort_mu_
};

}  // namespace aex::exploration
