// Service: aexd as a long-running service — one workcell (the simulated one, from its scene),
// explorations of it as sessions, each on a blackboard database of its own in the state
// directory (daemon/sessions.h): the current one resumed after a restart, a new one created or
// an older one resumed on a client's word; the exploration on a thread of its own, and the
// JSON-RPC methods of docs/protocol.md registered on a dispatcher for the network to call.
//
// Threads: the exploration thread alone touches the engine and the devices; a method that
// needs them is queued to it and waited for (a step runs there too). Methods that only read
// the blackboard read a snapshot on the caller's thread. Abort is taken at once from any
// thread. Every public method is safe from any thread.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "base/status.h"
#include "daemon/config.h"
#include "daemon/rpc.h"
#include "daemon/sessions.h"
#include "daemon/sim_cell.h"
#include "exploration/engine.h"

namespace aex::daemon {

class Service {
 public:
  // Opens the cell and the engine on the current session's database (the first session made
  // when there is none; resumed when it holds this cell's exploration), the token (generated into
  // state_dir/token at first start unless configured) and starts the exploration thread, paused in
  // operator mode: nothing moves until a client says step, choose or run. Errors name what is
  // wrong.
  static Result<std::unique_ptr<Service>> Start(const ServiceConfig& config);
  ~Service();  // aborts what runs, stops the thread, records the stop, closes the database

  const RpcDispatcher& dispatcher() const { return dispatcher_; }
  const std::string& token() const { return token_; }
  const ServiceConfig& config() const { return config_; }

  // SIGTERM: the running action is aborted, the exploration thread stops after committing.
  void Shutdown(const std::string& why);
  // Called on the exploration thread after each step and each change a client asked for (the
  // server's Wake, so that subscribers hear of it at once). Set it before clients connect.
  void set_on_change(std::function<void()> f) {
    std::lock_guard<std::mutex> lock(mu_);
    on_change_ = std::move(f);
  }
  // SIGHUP: the rules reloaded on the exploration thread; a bad file is refused and logged.
  void ReloadRules();
  // The notifications of the events after a subscriber's cursor (at most `max`), the cursor
  // advanced past them. A subscriber of a session the service has left is first sent
  // {"method": "session", "params": {"session": N, "previous": M}} and then the new session's
  // events from its first. Any thread.
  std::vector<std::string> EventLines(CallContext& cursor, size_t max) const;
  // How the exploration is doing in a line (for systemd's STATUS), or "" when the exploration
  // thread does not answer within a second (then the watchdog is not fed). Any thread.
  std::string StatusLine();
  // A line for the log (structured: key=value), with the time.
  void Log(const std::string& level, const std::string& message) const;

 private:
  Service() = default;
  void Loop();
  // Runs `task` on the exploration thread and waits for its result (Unavailable past `timeout`).
  Result<nlohmann::json> OnExplorationThread(std::function<Result<nlohmann::json>()> task,
                                             std::optional<std::chrono::milliseconds> timeout = {});
  // One step with the integrations before and after it (how many ran before in
  // `*settled_before`); a stop is recorded (exploration thread).
  Result<exploration::StepResult> StepOnce(int* settled_before = nullptr);
  // Records that the exploration stopped, with why (exploration thread).
  void RecordStop(const std::string& reason);
  void Register();
  // The status of the exploration (exploration thread).
  nlohmann::json StatusJson();
  // After each step and each task on the exploration thread: StatusJson() kept for the status
  // method (so that a client never waits for the exploration thread to be told the status),
  // and on_change_ called.
  void AfterChange();

  // The session the service works on. The cell is declared before the engine that drives it,
  // so that the engine goes first.
  struct Active {
    int number = 0;
    std::string db;
    std::shared_ptr<SimCell> cell;
    std::shared_ptr<exploration::Engine> engine;
  };
  // A fresh cell (the scene as its file describes it) and an engine on the session's database.
  Result<std::shared_ptr<Active>> Open(const std::string& db_path) const;
  // Leaves the current session (its stop recorded, its figures kept in the index) for session
  // `number` of `next` (the index with it), which is opened first: when it cannot be, the
  // current one stays and the index is not changed. Exploration thread.
  Status MoveTo(SessionIndex next, int number, const std::string& why);
  // The current session's actions and stop reason into its entry of `index`.
  void KeepFigures(SessionIndex* index);
  // Any thread.
  std::shared_ptr<const Active> active() const;
  // Exploration thread only.
  exploration::Engine& engine() { return *active_->engine; }
  SimCell& cell() { return *active_->cell; }
  nlohmann::json SessionsJson();

  ServiceConfig config_;
  mutable std::mutex active_mu_;
  std::shared_ptr<Active> active_;  // written on the exploration thread under active_mu_
  SessionIndex index_;              // exploration thread
  RpcDispatcher dispatcher_;
  std::string token_;

  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> queue_;  // guarded by mu_
  bool running_ = false;                     // guarded by mu_: run steps until a stop
  bool stopping_ = false;                    // guarded by mu_
  std::string stop_reason_;                  // guarded by mu_: why the exploration stopped
  std::string shutdown_reason_;              // guarded by mu_
  std::function<void()> on_change_;          // guarded by mu_
  bool stop_recorded_ = false;               // exploration thread: the last stop is on record
  std::mutex status_mu_;
  std::string status_;  // guarded by status_mu_: StatusJson() as text
  std::mutex objects_mu_;
  std::pair<int, int64_t> objects_at_{0, -1};  // guarded: the session and sequence number of
  std::string objects_;                        // the objects method's last answer

  std::thread thread_;
};

}  // namespace aex::daemon
