// FrameTree: named coordinate frames, each with a pose relative to its parent, and the
// transform between any two of them (robot base, flange, camera, laser, pad, wrist sensor).
//
// Not thread-safe: guard it externally when it is shared. Frames are never removed; a frame's
// pose may be updated (the flange moves with the arm).
#pragma once

#include <map>
#include <string>

#include "base/status.h"
#include "geometry/pose.h"

namespace aex::geometry {

class FrameTree {
 public:
  // The tree starts with one frame, `root`, which has no parent.
  explicit FrameTree(std::string root = "base");

  const std::string& root() const { return root_; }

  // Adds `name` with `parent_T_name`. Errors: the name exists, or the parent does not.
  Status Add(const std::string& name, const std::string& parent, const Pose& parent_T_name);
  // Replaces the pose of an existing non-root frame relative to its parent.
  Status Set(const std::string& name, const Pose& parent_T_name);
  bool Has(const std::string& name) const;

  // to_T_from: maps coordinates in `from` into coordinates in `to`.
  Result<Pose> Transform(const std::string& to, const std::string& from) const;

 private:
  struct Node {
    std::string parent;
    Pose parent_T_self;
  };
  // root_T_name by walking up to the root.
  Pose RootPose(const std::string& name) const;

  std::string root_;
  std::map<std::string, Node> nodes_;
};

}  // namespace aex::geometry
