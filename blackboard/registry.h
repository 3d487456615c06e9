// DescriptorRegistry: the descriptor names the blackboard accepts, each with the entity kind
// it describes and the type of its value. It starts with the eleven descriptors of the
// reference's Table 3.3; the rules register more (object.category, object.model, ...).
//
// Thread-compatible: register everything before the blackboard is opened; afterwards it is
// only read.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "base/status.h"
#include "blackboard/types.h"
#include "blackboard/value.h"

namespace aex::blackboard {

struct DescriptorSpec {
  std::string name;       // "surface.plane"
  EntityKind level;       // the kind of entity it describes
  ValueType type;         // the form of its value
  std::string reference;  // "d7" for the reference's descriptors, empty for ours
  std::string title;      // "Surface normal"
};

class DescriptorRegistry {
 public:
  // An empty registry.
  DescriptorRegistry() = default;

  // d1..d11 of Table 3.3 under the names of docs/design.md (the vocabulary).
  static DescriptorRegistry Builtin();

  // Adds `spec`. Registering a name again with the same level and type is not an error;
  // with a different level or type it is.
  Status Register(const DescriptorSpec& spec);

  // nullptr when the name is not registered.
  const DescriptorSpec* Find(const std::string& name) const;
  // Every spec, ordered by name.
  std::vector<const DescriptorSpec*> All() const;
  size_t size() const { return specs_.size(); }

 private:
  std::map<std::string, DescriptorSpec> specs_;
};

}  // namespace aex::blackboard
