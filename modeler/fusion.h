// Fusing repeated estimates of the same surface: planes that agree within their uncertainty
// (or within fixed floors) are one surface, estimated by an inverse-variance weighted mean;
// the rest stay apart. Without this, five noisy measurements of one face become five planes
// and the modeler makes sliver faces and extra vertices out of them.
//
// Pure functions; thread-safe.
#pragma once

#include <span>
#include <vector>

#include "modeler/halfspace_modeler.h"

namespace aex::modeler {

struct FusionOptions {
  // Two estimates are the same surface when their normals are within this many combined
  // sigmas (and at least min_angle_rad) and their offsets likewise (at least min_offset_m).
  // Four: the angle between two noisy normals is Rayleigh-distributed, and a 3-sigma gate
  // would split about one surface in a hundred.
  double gate_sigmas = 4.0;
  double min_angle_rad = 2.0 * 3.14159265358979 / 180.0;
  double min_offset_m = 0.002;
  // Where offsets are compared: the planes' signed distances from this point (the object's
  // centre, say). Compared at the origin instead, a small tilt of a face far from the origin
  // would look like a large shift.
  Vec3 reference_point = Vec3::Zero();
};

struct FusedPlane {
  SensedPlane plane;         // the weighted estimate, with its (smaller) sigmas
  std::vector<int> members;  // indices of the estimates it fuses, ascending
};

// True when the two estimates are the same surface.
bool SameSurface(const SensedPlane& a, const SensedPlane& b, const FusionOptions& options = {});

// Groups the estimates into surfaces (greedy, in order: each joins the first group whose
// fused estimate it matches) and returns one fused plane per group, in order of first member.
std::vector<FusedPlane> FusePlanes(std::span<const SensedPlane> estimates,
                                   const FusionOptions& options = {});

}  // namespace aex::modeler
