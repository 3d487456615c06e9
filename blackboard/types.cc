#include "blackboard/types.h"

#include <array>
#include <utility>

namespace aex::blackboard {

namespace {

template <typename E, size_t N>
std::optional<E> Parse(const std::array<std::pair<E, const char*>, N>& table,
                       std::string_view name) {
  for (const auto& [value, text] : table) {
    if (name == text) return value;
  }
  return std::nullopt;
}

template <typename E, size_t N>
const char* Lookup(const std::array<std::pair<E, const char*>, N>& table, E value) {
  for (const auto& [v, text] : table) {
    if (v == value) return text;
  }
  return "?";
}

constexpr std::array<std::pair<EntityKind, const char*>, 5> kEntityKinds = {{
    {EntityKind::kWorkspace, "workspace"},
    {EntityKind::kObject, "object"},
    {EntityKind::kSurface, "surface"},
    {EntityKind::kEdge, "edge"},
    {EntityKind::kVertex, "vertex"},
}};

constexpr std::array<std::pair<DescriptorStatus, const char*>, 4> kStatuses = {{
    {DescriptorStatus::kHypothesized, "hypothesized"},
    {DescriptorStatus::kVerified, "verified"},
    {DescriptorStatus::kRejected, "rejected"},
    {DescriptorStatus::kSuperseded, "superseded"},
}};

constexpr std::array<std::pair<ActionState, const char*>, 4> kActionStates = {{
    {ActionState::kRunning, "running"},
    {ActionState::kSucceeded, "succeeded"},
    {ActionState::kFailed, "failed"},
    {ActionState::kInterrupted, "interrupted"},
}};

constexpr std::array<std::pair<FailureKind, const char*>, 10> kFailureKinds = {{
    {FailureKind::kNone, "none"},
    {FailureKind::kSensorFault, "sensor_fault"},
    {FailureKind::kUnreachable, "unreachable"},
    {FailureKind::kTargetGone, "target_gone"},
    {FailureKind::kNoReading, "no_reading"},
    {FailureKind::kNoResult, "no_result"},
    {FailureKind::kAborted, "aborted"},
    {FailureKind::kRefused, "refused"},
    {FailureKind::kInterrupted, "interrupted"},
    {FailureKind::kCrashed, "crashed"},
}};

}  // namespace

const char* Name(EntityKind kind) { return Lookup(kEntityKinds, kind); }
std::optional<EntityKind> ParseEntityKind(std::string_view name) {
  return Parse(kEntityKinds, name);
}

std::string WithArticle(EntityKind kind) {
  return std::string(kind == EntityKind::kObject ? "an " : "a ") + Name(kind);
}

std::optional<EntityKind> ParentKind(EntityKind kind) {
  switch (kind) {
    case EntityKind::kWorkspace:
      return std::nullopt;
    case EntityKind::kObject:
      return EntityKind::kWorkspace;
    case EntityKind::kSurface:
      return EntityKind::kObject;
    case EntityKind::kEdge:
    case EntityKind::kVertex:
      return EntityKind::kSurface;
  }
  return std::nullopt;
}

const char* Name(DescriptorStatus status) { return Lookup(kStatuses, status); }
std::optional<DescriptorStatus> ParseDescriptorStatus(std::string_view name) {
  return Parse(kStatuses, name);
}

bool IsLive(DescriptorStatus status) {
  return status == DescriptorStatus::kHypothesized || status == DescriptorStatus::kVerified;
}

bool CanChange(DescriptorStatus from, DescriptorStatus to) {
  if (!IsLive(from) || from == to) return false;
  if (from == DescriptorStatus::kVerified) return to != DescriptorStatus::kHypothesized;
  return true;
}

const char* Name(ActionState state) { return Lookup(kActionStates, state); }
std::optional<ActionState> ParseActionState(std::string_view name) {
  return Parse(kActionStates, name);
}

const char* Name(FailureKind kind) { return Lookup(kFailureKinds, kind); }
std::optional<FailureKind> ParseFailureKind(std::string_view name) {
  return Parse(kFailureKinds, name);
}

}  // namespace aex::blackboard
