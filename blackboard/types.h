// The blackboard's vocabulary: ids, the entity hierarchy (workspace -> object -> surface ->
// edge / vertex), descriptor statuses and action states, with their names as stored.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace aex::blackboard {

// Ids start at 1 and are never reused. 0 means "none".
using EntityId = int64_t;
using DescriptorId = int64_t;
using ActionId = int64_t;
using SessionId = int64_t;
using ObservationId = int64_t;
using DecisionId = int64_t;
// One monotonic sequence number per change, across all kinds of change.
using Seq = int64_t;

enum class EntityKind { kWorkspace, kObject, kSurface, kEdge, kVertex };

// "workspace", "object", ...
const char* Name(EntityKind kind);
// "a workspace", "an object", ... for messages.
std::string WithArticle(EntityKind kind);
std::optional<EntityKind> ParseEntityKind(std::string_view name);
// The kind a parent of `kind` must have; nullopt for a workspace (a root).
std::optional<EntityKind> ParentKind(EntityKind kind);

// hypothesized -> verified | rejected | superseded; verified -> rejected | superseded;
// rejected and superseded are final.
enum class DescriptorStatus { kHypothesized, kVerified, kRejected, kSuperseded };

const char* Name(DescriptorStatus status);
std::optional<DescriptorStatus> ParseDescriptorStatus(std::string_view name);
// True for hypothesized and verified: the descriptor holds now.
bool IsLive(DescriptorStatus status);
bool CanChange(DescriptorStatus from, DescriptorStatus to);

enum class ActionState { kRunning, kSucceeded, kFailed, kInterrupted };

const char* Name(ActionState state);
std::optional<ActionState> ParseActionState(std::string_view name);

// Why an action failed, as a kind the scheduler acts on (the action's reason says it for
// people). kNone for an action that did not fail.
enum class FailureKind {
  kNone,
  kSensorFault,  // the sensor broke, answered with an error, or timed out: counts against it
  kUnreachable,  // the arm cannot take a pose the mechanism needs: trying again will not help
  kTargetGone,   // what the mechanism works on is no longer on the blackboard (superseded)
  kNoReading,    // the sensor answered but read nothing usable (no return, no contact)
  kNoResult,     // the readings came but do not give the descriptor (too few edges, no plane)
  kAborted,      // the operator stopped the arm
  kRefused,      // the blackboard refused what the mechanism posted
  kInterrupted,  // the process ended while it ran
  kCrashed,      // the knowledge source threw instead of reporting a failure
};

const char* Name(FailureKind kind);
std::optional<FailureKind> ParseFailureKind(std::string_view name);

}  // namespace aex::blackboard
