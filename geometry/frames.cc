#include "geometry/frames.h"

namespace aex::geometry {

FrameTree::FrameTree(std::string root) : root_(std::move(root)) {}

bool FrameTree::Has(const std::string& name) const {
  return name == root_ || nodes_.count(name) > 0;
}

Status FrameTree::Add(const std::string& name, const std::string& parent,
                      const Pose& parent_T_name) {
  if (Has(name)) return InvalidArgument("frame '" + name + "' already exists");
  if (!Has(parent)) {
    return NotFound("parent frame '" + parent + "' of '" + name + "' does not exist");
  }
  nodes_[name] = Node{parent, parent_T_name};
  return Status::Ok();
}

Status FrameTree::Set(const std::string& name, const Pose& parent_T_name) {
  auto it = nodes_.find(name);
  if (it == nodes_.end()) {
    return NotFound("frame '" + name + "' does not exist (or is the root, which has no pose)");
  }
  it->second.parent_T_self = parent_T_name;
  return Status::Ok();
}

Pose FrameTree::RootPose(const std::string& name) const {
  Pose pose;
  std::string at = name;
  while (at != root_) {
    const Node& node = nodes_.at(at);
    pose = node.parent_T_self * pose;
    at = node.parent;
  }
  return pose;
}

Result<Pose> FrameTree::Transform(const std::string& to, const std::string& from) const {
  if (!Has(to)) return NotFound("frame '" + to + "' does not exist");
  if (!Has(from)) return NotFound("frame '" + from + "' does not exist");
  return RootPose(to).Inverse() * RootPose(from);
}

}  // namespace aex::geometry
