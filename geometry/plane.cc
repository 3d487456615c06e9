#include "geometry/plane.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace aex::geometry {

namespace {
bool Finite(const Vec3& v) { return v.allFinite(); }
}  // namespace

Result<Plane> Plane::Create(const Vec3& normal, double offset) {
  if (!Finite(normal) || !std::isfinite(offset)) {
    return InvalidArgument("plane has a non-finite normal or offset; expected finite numbers");
  }
  const double length = normal.norm();
  if (length < 1e-12) return InvalidArgument("plane normal has zero length; expected a direction");
  // A normal that is already unit stays exactly as given, so that planes read back from
  // storage are bit-for-bit the ones written.
  if (std::abs(length - 1.0) <= 4 * std::numeric_limits<double>::epsilon()) {
    return Plane(normal, offset);
  }
  return Plane(normal / length, offset / length);
}

Result<Plane> Plane::FromPointNormal(const Vec3& point, const Vec3& normal) {
  if (!Finite(point)) return InvalidArgument("plane point is not finite");
  Result<Plane> p = Create(normal, 0.0);
  if (!p.ok()) return p;
  return Plane(p->normal(), p->normal().dot(point));
}

Vec3 NewellNormal(std::span<const Vec3> points) {
  Vec3 n = Vec3::Zero();
  const size_t count = points.size();
  for (size_t i = 0; i < count; ++i) {
    const Vec3& a = points[i];
    const Vec3& b = points[(i + 1) % count];
    n.x() += (a.y() - b.y()) * (a.z() + b.z());
    n.y() += (a.z() - b.z()) * (a.x() + b.x());
    n.z() += (a.x() - b.x()) * (a.y() + b.y());
  }
  return n;
}

Result<Plane> Plane::FromPoints(std::span<const Vec3> points) {
  if (points.size() < 3) {
    return InvalidArgument("a plane needs three or more points, got " +
                           std::to_string(points.size()));
  }
  Vec3 centroid = Vec3::Zero();
  double extent = 0.0;
  for (const Vec3& p : points) {
    if (!Finite(p)) return InvalidArgument("a plane point is not finite");
    centroid += p;
  }
  centroid /= static_cast<double>(points.size());
  for (const Vec3& p : points) extent = std::max(extent, (p - centroid).norm());
  const Vec3 n = NewellNormal(points);
  // |n| is twice the projected area; compare it with the square of the points' spread so the
  // test does not depend on units.
  if (extent == 0.0 || n.norm() < 1e-9 * extent * extent) {
    return InvalidArgument(
        "the points are collinear or coincident; expected three or more "
        "points spanning a plane");
  }
  const Vec3 unit = n.normalized();
  return Plane(unit, unit.dot(centroid));
}

Plane Plane::Flipped() const { return Plane(-n_, -d_); }

Plane Plane::Transformed(const Pose& parent_T_plane_frame) const {
  const Vec3 n = parent_T_plane_frame.Rotate(n_);
  const Vec3 point = parent_T_plane_frame * (d_ * n_);
  return Plane(n, n.dot(point));
}

double Plane::AngleTo(const Plane& other) const {
  return std::acos(std::clamp(n_.dot(other.n_), -1.0, 1.0));
}

std::pair<Vec3, Vec3> PlaneBasis(const Vec3& normal) {
  const Vec3 a = std::abs(normal.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  const Vec3 u = normal.cross(a).normalized();
  return {u, normal.cross(u)};
}

}  // namespace aex::geometry
