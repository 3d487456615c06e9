// The records the blackboard keeps: what exists (entities), what is known about it
// (descriptors), what was done to learn it (actions, with their raw observations), who chose
// what (decisions) and the order of every change (events). Plain structs; thread-compatible.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "blackboard/types.h"
#include "blackboard/value.h"
#include "geometry/pose.h"

namespace aex::blackboard {

struct Session {
  SessionId id = 0;
  Seq seq = 0;
  std::string name;
  double started_at = 0;  // wall clock, Unix seconds
  std::string config_json = "{}";
};

struct Entity {
  EntityId id = 0;
  Seq seq = 0;
  EntityKind kind = EntityKind::kWorkspace;
  EntityId parent = 0;  // 0 for a workspace
  std::string label;
  ActionId action = 0;  // the action that found it; 0 when made by hand
};

// Where a descriptor came from.
struct Provenance {
  std::string knowledge_source;  // "vision.localize_objects"
  std::string sensor;            // "vision", "range", "force", "tactile", or "none"
  ActionId action = 0;
};

struct Descriptor {
  DescriptorId id = 0;
  Seq seq = 0;
  EntityId entity = 0;
  std::string name;
  Value value;
  // The status it has now (in a snapshot: at that snapshot).
  DescriptorStatus status = DescriptorStatus::kHypothesized;
  // The status it was posted with.
  DescriptorStatus posted_status = DescriptorStatus::kHypothesized;
  Uncertainty uncertainty;
  Provenance provenance;
  DescriptorId supersedes = 0;  // 0: a first estimate
  double time_s = 0;            // robot time of the sensing
  double recorded_at = 0;       // wall clock, Unix seconds
};

struct StatusChange {
  Seq seq = 0;
  DescriptorId descriptor = 0;
  DescriptorStatus status = DescriptorStatus::kHypothesized;
  ActionId action = 0;
  std::string reason;
};

struct Action {
  ActionId id = 0;
  Seq seq = 0;
  SessionId session = 0;
  std::string knowledge_source;
  std::string sensor;
  EntityId target = 0;  // 0: no target (e.g. the whole cell before a workspace exists)
  ActionState state = ActionState::kRunning;
  FailureKind failure = FailureKind::kNone;  // what kind of failure; kNone unless failed
  std::string reason;  // why it failed or was interrupted, for people; empty on success
  double started_at = 0;
  double finished_at = 0;
  Seq finished_seq = 0;
  double robot_time_s = 0;
  int64_t descriptor_count = 0;
};

// A raw observation: an image, a range scan, a tactile imprint, a force reading.
struct ObservationInfo {
  ObservationId id = 0;
  Seq seq = 0;
  ActionId action = 0;
  std::string kind;    // "image", "range_scan", "tactile_imprint", "force_reading", ...
  std::string sensor;  // "vision", ...
  std::optional<geometry::Pose> sensor_pose;  // the sensor frame in the robot frame
  std::string encoding;                       // "png", "f64le", "json", ...
  std::string meta_json = "{}";
  int64_t size_bytes = 0;
};

struct Observation {
  ObservationInfo info;
  std::vector<uint8_t> data;
};

struct Decision {
  DecisionId id = 0;
  Seq seq = 0;
  SessionId session = 0;
  double decided_at = 0;
  std::string chooser;  // "rules" or "operator"
  std::string knowledge_source;
  EntityId target = 0;
  ActionId action = 0;  // the action it started, 0 when none
  std::string explanation_json = "{}";
};

enum class EventKind {
  kSessionStarted,
  kActionStarted,
  kActionFinished,
  kEntityCreated,
  kObservationStored,
  kDescriptorPosted,
  kStatusChanged,
  kDecisionRecorded,
};
const char* Name(EventKind kind);

// One change. `subject` is the id of the session, action, entity, observation, descriptor
// (for both posted and status changes) or decision it concerns.
struct Event {
  Seq seq = 0;
  EventKind kind = EventKind::kSessionStarted;
  int64_t subject = 0;
  ActionId action = 0;
  EntityId entity = 0;
};

}  // namespace aex::blackboard
