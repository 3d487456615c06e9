// The control loop's decisions: which activation runs next, in which mode, under which
// operator overrides, and when exploration stops — each decision with its explanation (the
// candidates, their ratings and the contributions behind them, the winner, and who chose).
//
// The controller does not run knowledge sources: the daemon offers it the candidates, runs
// what it chooses, and reports the outcome back (Record), from which the controller keeps
// each sensor's health (graceful degradation), each activation's failures and each object's
// progress.
//
// Modes: kAuto runs the best activation; kOperator waits until the operator chooses one (as
// the reference did, showing the agenda with costs); kStep runs the best one and then pauses.
//
// Thread-compatible: the exploration thread calls it; a server thread passing overrides in
// must hold the daemon's lock.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "scheduler/agenda.h"

namespace aex::scheduler {

enum class Mode { kAuto, kOperator, kStep };
const char* Name(Mode mode);
std::optional<Mode> ParseMode(const std::string& name);

// The application goal (section 1.3): what counts as done.
struct Goal {
  enum class Kind { kFull, kRecognition, kDescriptors } kind = Kind::kFull;
  std::vector<std::string> descriptors;  // kDescriptors: every object must have these
};

struct Override {
  std::string who, why, what;
  double at = 0;  // wall clock, Unix seconds
};

struct SensorState {
  bool usable = true;
  std::string reason;  // why not
  int consecutive_failures = 0;
  int runs = 0, failures = 0;
};

struct Outcome {
  bool failed = false;
  blackboard::FailureKind failure = blackboard::FailureKind::kNone;  // the kind, when failed
  std::string reason;                                                // for people
  size_t descriptors = 0;                                            // posted
  double robot_time_s = 0;
};

struct Choice {
  std::optional<Activation> run;  // what to run now
  bool waiting = false;           // for the operator (operator mode, or paused)
  std::string stop_reason;        // non-empty: exploration is over
  std::string chooser;            // "rules" or "operator"
  std::string explanation_json;   // the decision, as stored with it
};

class Controller {
 public:
  Controller(const Rulebook* rules, SchedulingPolicy policy, Mode mode = Mode::kAuto,
             Goal goal = {});

  // Chooses the next step from the candidates on this state. An activation that settles what
  // an earlier one found (Candidate::settles: the data integration) runs first, in every mode
  // and even when paused or with an operator's choice pending (that choice stays pending);
  // then the operator's choice, then in auto and step mode the best activation.
  Choice Decide(const blackboard::State& state, const std::vector<Candidate>& candidates);
  // What the chosen activation did; `after` is the blackboard after it. An object's progress
  // is measured once what the action found is settled: after the data integration it leads
  // to (or at the next decision when none is offered), so that an estimate folded into a
  // surface already known counts as no progress.
  void Record(const Activation& ran, const Outcome& outcome, const blackboard::State& after);
  // An action of an earlier run of this session, read back from the blackboard when a session
  // resumes: counts its failures against its activation and its sensor as Record did.
  void Replay(const blackboard::Action& action);
  // True while an operator's choice waits for the next decision.
  bool choice_pending() const { return chosen_.has_value(); }

  // The agenda as it would be rated now (for an operator's view).
  Agenda Rate(const blackboard::State& state, const std::vector<Candidate>& candidates) const;

  // The check made once more just before the chosen activation runs, on the blackboard as it
  // is then and the candidates the knowledge sources offer then: is it still on the agenda
  // (its target there, its inputs not superseded, its sensor usable, no override against it)?
  // False with why when it no longer holds; the caller decides again.
  bool StillHolds(const Activation& chosen, const blackboard::State& state,
                  const std::vector<Candidate>& candidates, std::string* why) const;

  // --- Overrides: each is recorded with who, why and when; errors name what is wrong. ---
  // Run this activation next (it must still be on the agenda when the next decision is made,
  // or that decision reports that it no longer holds).
  Status Choose(const std::string& knowledge_source, blackboard::EntityId target,
                const std::string& who, const std::string& why);
  Status BanSensor(const std::string& sensor, bool banned, const std::string& who,
                   const std::string& why);
  Status PreferSensor(const std::string& sensor, double factor, const std::string& who,
                      const std::string& why);
  Status DisableSource(const std::string& knowledge_source, bool disabled, const std::string& who,
                       const std::string& why);
  Status SetRuleWeight(const std::string& rule, double factor, const std::string& who,
                       const std::string& why);
  void SetMode(Mode mode, const std::string& who, const std::string& why);
  void Pause(const std::string& who, const std::string& why);
  void Resume(const std::string& who, const std::string& why);
  void Abort(const std::string& who, const std::string& why);
  // Replaces the rules (a reload); the agenda is rebuilt from the blackboard at the next
  // decision, so nothing of it is lost.
  void Reload(SchedulingPolicy policy, const std::string& who);

  // A sensor's state as the device reports it (unavailable from the start, for example).
  void SetSensorUsable(const std::string& sensor, bool usable, const std::string& reason);
  // A sensor that is still usable but worse than it should be (readings dropping out, replies
  // timing out): listed among the degraded ones, with why, and kept on the agenda.
  void NoteSensorDegraded(const std::string& sensor, const std::string& reason);
  const std::map<std::string, SensorState>& sensors() const { return sensors_; }
  // Sensors that were unusable or degraded at some point, with why (the latest reason; an
  // unusable sensor's reason is not replaced by a mere degradation).
  const std::map<std::string, std::string>& degraded() const { return degraded_; }
  const std::vector<Override>& overrides() const { return overrides_; }
  // Objects whose exploration ended, with why ("no progress over the last 4 actions").
  const std::map<blackboard::EntityId, std::string>& finished_objects() const { return finished_; }
  Mode mode() const { return mode_; }
  bool paused() const { return paused_; }
  bool aborted() const { return !aborted_.empty(); }
  int actions() const { return actions_; }

 private:
  std::set<std::string> Usable() const;
  struct Held;
  static Held HeldBy(const blackboard::State& state, blackboard::EntityId object);
  void Log(const std::string& who, const std::string& why, const std::string& what);
  bool GoalReached(const blackboard::State& state, std::string* why) const;
  std::vector<Candidate> Filter(const blackboard::State& state,
                                const std::vector<Candidate>& candidates,
                                std::vector<Excluded>* dropped) const;

  const Rulebook* rules_;
  SchedulingPolicy policy_;
  Mode mode_;
  Goal goal_;
  Control control_;
  bool paused_ = false;
  std::string aborted_;
  std::optional<std::pair<std::string, blackboard::EntityId>> chosen_;
  std::string chosen_by_;
  std::map<std::string, SensorState> sensors_;
  std::map<std::string, std::string> degraded_;
  struct Failures {
    int count = 0;
    bool final = false;  // the arm cannot reach it: trying again would not help
    std::string last;
  };
  std::map<std::pair<std::string, blackboard::EntityId>, Failures> failures_;
  // Per object: whether each of its recent actions changed anything (the progress measure
  // compares what it held before and after).
  struct Held {
    std::set<std::pair<blackboard::EntityId, std::string>> descriptors;  // current, on it and below
    std::string features;  // of its model, "" without one
    double volume_m3 = 0;
    size_t suspected = 0;  // faces its views suspected (object.views "suspected_faces")
    size_t to_verify = 0;  // faces its model asks to have measured (object.verification)
    size_t aimed_at = 0;   // places its views were aimed at (object.views "face"), told apart
  };
  std::map<blackboard::EntityId, std::vector<bool>> progress_;
  // What the object of the activation chosen last held when it was chosen.
  std::optional<std::pair<blackboard::EntityId, Held>> held_before_;
  // Per object: what it held before the actions whose findings are not settled yet.
  struct Unsettled {
    std::optional<Held> before;  // empty when the action was not chosen here
    bool posted = false;         // the actions posted something
  };
  std::map<blackboard::EntityId, Unsettled> unsettled_;
  void CountFailure(const std::string& knowledge_source, const std::string& sensor,
                    blackboard::EntityId target, blackboard::FailureKind failure,
                    const std::string& reason);
  // Measures the object's progress over its unsettled actions, on `now`.
  void Settle(blackboard::EntityId object, const blackboard::State& now);
  // One more action on the object, which changed it or not; past the progress window without
  // a change, the object is finished.
  void Progressed(blackboard::EntityId object, bool changed);
  std::map<blackboard::EntityId, std::string> finished_;
  std::map<blackboard::EntityId, std::set<std::string>> tried_;  // knowledge sources, by object
  std::vector<Override> overrides_;
  int actions_ = 0;
};

}  // namespace aex::scheduler
