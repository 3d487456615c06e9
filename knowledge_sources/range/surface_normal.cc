#include "knowledge_sources/range/surface_normal.h"

#include <cmath>

#include "geometry/angles.h"

namespace aex::knowledge_sources::range {

Result<geometry::Plane> NormalFromPoints(std::span<const geometry::Vec3> points,
                                         const geometry::Vec3& sensor) {
  Result<geometry::Plane> p = geometry::Plane::FromPoints(points);
  if (!p.ok()) return p.status().WithContext("surface normal");
  if (p->SignedDistance(sensor) < 0) return p->Flipped();
  return p;
}

AlignmentAngles Alignment(const geometry::Vec3& n) {
  const double nxy = std::hypot(n.x(), n.y());
  AlignmentAngles a;
  a.d_deg = nxy > 1e-12 ? 90.0 + geometry::Degrees(std::atan(n.z() / nxy)) : 180.0;
  if (std::abs(n.x()) > 1e-12) {
    a.e_deg = geometry::Degrees(std::atan(n.y() / n.x()));
  } else if (std::abs(n.y()) > 1e-12) {
    a.e_deg = n.y() > 0 ? -90.0 : 90.0;
  } else {
    a.e_deg = 0.0;
  }
  return a;
}

}  // namespace aex::knowledge_sources::range
