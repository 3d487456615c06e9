#include "geometry/ray.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace aex::geometry {

Ray::Ray(const Vec3& origin, const Vec3& direction) : origin_(origin) {
  const double length = direction.norm();
  assert(length > 0.0 && "a ray needs a non-zero direction");
  direction_ = direction / length;
}

std::optional<double> Ray::Intersect(const Plane& plane) const {
  const double denom = plane.normal().dot(direction_);
  if (std::abs(denom) < 1e-12) return std::nullopt;
  const double t = -plane.SignedDistance(origin_) / denom;
  if (t < 0.0) return std::nullopt;
  return t;
}

double Ray::DistanceTo(const Vec3& point) const {
  const Vec3 v = point - origin_;
  const double t = std::max(0.0, v.dot(direction_));
  return (v - t * direction_).norm();
}

Ray Ray::Transformed(const Pose& parent_T_ray_frame) const {
  return Ray(parent_T_ray_frame * origin_, parent_T_ray_frame.Rotate(direction_));
}

Vec3 Segment3::Direction() const {
  const Vec3 d = b - a;
  const double length = d.norm();
  return length > 0.0 ? Vec3(d / length) : Vec3(Vec3::Zero());
}

double Segment3::DistanceTo(const Vec3& point) const {
  const Vec3 d = b - a;
  const double length2 = d.squaredNorm();
  if (length2 == 0.0) return (point - a).norm();
  const double t = std::clamp((point - a).dot(d) / length2, 0.0, 1.0);
  return (point - (a + t * d)).norm();
}

}  // namespace aex::geometry
