// Ray (origin + unit direction) and Segment3 (two end points): value types for a camera
// pixel's line of sight, a laser beam, and an edge. Thread-compatible.
#pragma once

#include <optional>

#include "geometry/plane.h"

namespace aex::geometry {

class Ray {
 public:
  // Normalizes `direction`; a zero direction is a bug (asserted).
  Ray(const Vec3& origin, const Vec3& direction);

  const Vec3& origin() const { return origin_; }
  const Vec3& direction() const { return direction_; }
  Vec3 At(double t) const { return origin_ + t * direction_; }

  // The distance t >= 0 along the ray at which it meets `plane`; nullopt when it is parallel
  // to the plane (within 1e-12) or the plane is behind the origin.
  std::optional<double> Intersect(const Plane& plane) const;
  // The distance from `point` to the nearest point of the ray (t >= 0).
  double DistanceTo(const Vec3& point) const;
  Ray Transformed(const Pose& parent_T_ray_frame) const;

 private:
  Vec3 origin_;
  Vec3 direction_;
};

struct Segment3 {
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::Zero();

  double Length() const { return (b - a).norm(); }
  Vec3 Midpoint() const { return 0.5 * (a + b); }
  // Unit direction from a to b; zero for a degenerate segment.
  Vec3 Direction() const;
  // The shortest distance from `point` to the segment.
  double DistanceTo(const Vec3& point) const;
};

}  // namespace aex::geometry
