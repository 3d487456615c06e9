#include "blackboard/registry.h"

namespace aex::blackboard {

DescriptorRegistry DescriptorRegistry::Builtin() {
  using K = EntityKind;
  using T = ValueType;
  DescriptorRegistry r;
  const DescriptorSpec specs[] = {
      {"workspace.object_count", K::kWorkspace, T::kCount, "d1", "Number of objects"},
      {"workspace.relative_positions", K::kWorkspace, T::kJson, "d2",
       "Relative positions of objects"},
      {"object.position", K::kObject, T::kPoint, "d3", "Position of an object"},
      {"object.bbox", K::kObject, T::kBox, "d4", "3-D bounding box"},
      {"object.surface_type", K::kObject, T::kText, "d5", "Object surface type"},
      {"object.compliance", K::kObject, T::kScalar, "d6", "Object compliance"},
      {"surface.plane", K::kSurface, T::kPlane, "d7", "Surface normal"},
      {"surface.adjacent", K::kSurface, T::kEntities, "d8", "Adjacent surfaces"},
      {"edge.pose", K::kEdge, T::kSegment, "d9", "3-D edge position/orientation"},
      {"edge.length", K::kEdge, T::kScalar, "d10", "Edge length"},
      {"vertex.location", K::kVertex, T::kPoint, "d11", "Vertex location"},
  };
  for (const DescriptorSpec& s : specs) {
    Status st = r.Register(s);
    (void)st;  // built-in names are distinct
  }
  return r;
}

Status DescriptorRegistry::Register(const DescriptorSpec& spec) {
  if (spec.name.empty()) return InvalidArgument("a descriptor needs a name");
  auto it = specs_.find(spec.name);
  if (it == specs_.end()) {
    specs_.emplace(spec.name, spec);
    return Status::Ok();
  }
  const DescriptorSpec& old = it->second;
  if (old.level != spec.level || old.type != spec.type) {
    return InvalidArgument("descriptor '" + spec.name + "' is already registered as a " +
                           Name(old.type) + " of " + WithArticle(old.level) + ", not a " +
                           Name(spec.type) + " of " + WithArticle(spec.level));
  }
  return Status::Ok();
}

const DescriptorSpec* DescriptorRegistry::Find(const std::string& name) const {
  auto it = specs_.find(name);
  return it == specs_.end() ? nullptr : &it->second;
}

std::vector<const DescriptorSpec*> DescriptorRegistry::All() const {
  std::vector<const DescriptorSpec*> all;
  for (const auto& [name, spec] : specs_) all.push_back(&spec);
  return all;
}

}  // namespace aex::blackboard
