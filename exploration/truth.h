// Truth: the comparison of an explored object with the scene object it is, which only a
// simulated cell can make. A report from a real cell has no truth section (docs/report-format.md).
//
// Const methods; safe to call from any thread once built.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "geometry/pose.h"

namespace aex::exploration {

class Truth {
 public:
  virtual ~Truth() = default;
  // The scene objects' ids.
  virtual std::vector<std::string> ids() const = 0;
  // The index of the scene object nearest (in the table plane) to an explored position.
  virtual std::optional<int> Nearest(const geometry::Vec3& position) const = 0;
  // The report's "truth" object (JSON text) for scene object `index`, comparing it with the
  // report's object (JSON text): its "model" (or null), "imprint" (or null) and "haptic_faces"
  // (each traced face's normal and the corners where its edges meet).
  virtual std::string CompareJson(int index, const std::string& object_json) const = 0;
  // The normal of the face of scene object `index` nearest in direction to `normal` (unit,
  // robot frame), or nothing when the object has no face within 20 deg of it.
  virtual std::optional<geometry::Vec3> FaceNormal(int index,
                                                   const geometry::Vec3& normal) const = 0;
  // The wrist sensor's true scale factors (relative to z's, as a calibration gives them) and
  // friction coefficient, as JSON text: {"scale": [x, y, 1], "friction_mu": mu}.
  virtual std::string ForceSensorJson() const = 0;
};

}  // namespace aex::exploration
