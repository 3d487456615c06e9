// ActionBatch: what one knowledge-source run leaves on the blackboard, gathered while the
// run goes on and handed to Blackboard::Commit, which writes it in one transaction: the
// outcome, the entities found, the raw observations, the descriptors and status changes.
//
// Entities created in the batch are named by the EntityRef that NewEntity returns until the
// commit gives them ids. A value type; thread-compatible.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "blackboard/records.h"

namespace aex::blackboard {

// A failure of a kind with its reason for people.
struct Failure {
  FailureKind kind = FailureKind::kNone;
  std::string reason;
};

// An existing entity (by id) or one created earlier in the same batch.
class EntityRef {
 public:
  // No entity: the parent of a workspace.
  EntityRef() = default;
  EntityRef(EntityId existing) : value_(existing) {}  // NOLINT: implicit by design

  bool is_none() const { return value_ == 0; }
  bool is_new() const { return value_ < 0; }
  EntityId existing_id() const { return value_ > 0 ? value_ : 0; }
  size_t new_index() const { return static_cast<size_t>(-value_ - 1); }

 private:
  friend class ActionBatch;
  static EntityRef New(size_t index) {
    EntityRef r;
    r.value_ = -static_cast<int64_t>(index) - 1;
    return r;
  }
  int64_t value_ = 0;
};

struct PostOptions {
  // Shorthands for the common cases.
  static PostOptions Superseding(DescriptorId old) {
    PostOptions o;
    o.supersedes = old;
    return o;
  }
  static PostOptions WithStatus(DescriptorStatus status) {
    PostOptions o;
    o.status = status;
    return o;
  }

  DescriptorStatus status = DescriptorStatus::kHypothesized;
  Uncertainty uncertainty;
  // The estimate this one replaces (same entity and name); it becomes superseded.
  DescriptorId supersedes = 0;
  // Robot time of the sensing; when unset, the batch's robot time.
  std::optional<double> time_s;
};

class ActionBatch {
 public:
  struct NewEntitySpec {
    EntityKind kind;
    EntityRef parent;
    std::string label;
  };
  struct Post {
    EntityRef entity;
    std::string name;
    Value value;
    PostOptions options;
  };
  struct Change {
    DescriptorId descriptor;
    DescriptorStatus status;
    std::string reason;
  };

  // The outcome. A batch starts as a success; Fail() makes it a failure of a kind (which the
  // scheduler acts on) with a reason a person can act on ("out of range: ..."). A failed
  // batch may keep observations (to trace the failure) but no entities, descriptors or
  // status changes: Commit refuses them.
  void Fail(FailureKind kind, std::string reason) {
    failed_ = true;
    failure_ = kind;
    reason_ = std::move(reason);
  }
  void Fail(Failure failure) { Fail(failure.kind, std::move(failure.reason)); }
  bool failed() const { return failed_; }
  FailureKind failure() const { return failure_; }
  const std::string& reason() const { return reason_; }

  // Robot time the action took, seconds.
  void set_robot_time_s(double t) { robot_time_s_ = t; }
  double robot_time_s() const { return robot_time_s_; }

  EntityRef NewEntity(EntityKind kind, EntityRef parent, std::string label) {
    entities_.push_back({kind, parent, std::move(label)});
    return EntityRef::New(entities_.size() - 1);
  }
  // Returns the index of the post in this batch (the receipt's descriptor ids follow it).
  size_t PostDescriptor(EntityRef entity, std::string name, Value value, PostOptions options = {}) {
    posts_.push_back({entity, std::move(name), std::move(value), std::move(options)});
    return posts_.size() - 1;
  }
  void ChangeStatus(DescriptorId id, DescriptorStatus status, std::string reason) {
    changes_.push_back({id, status, std::move(reason)});
  }
  void AddObservation(Observation observation) { observations_.push_back(std::move(observation)); }

  const std::vector<NewEntitySpec>& entities() const { return entities_; }
  const std::vector<Post>& posts() const { return posts_; }
  const std::vector<Change>& changes() const { return changes_; }
  const std::vector<Observation>& observations() const { return observations_; }
  std::vector<Observation>& mutable_observations() { return observations_; }
  std::vector<Post>& mutable_posts() { return posts_; }

 private:
  bool failed_ = false;
  FailureKind failure_ = FailureKind::kNone;
  std::string reason_;
  double robot_time_s_ = 0;
  std::vector<NewEntitySpec> entities_;
  std::vector<Post> posts_;
  std::vector<Change> changes_;
  std::vector<Observation> observations_;
};

// What a commit assigned, in the order of the batch.
struct CommitReceipt {
  std::vector<EntityId> entities;
  std::vector<ObservationId> observations;
  std::vector<DescriptorId> descriptors;
  Seq last_seq = 0;
};

}  // namespace aex::blackboard
