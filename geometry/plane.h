// Plane: the points x with n·x = offset, n a unit normal. As a half-space it is the side
// n·x <= offset ("inside"), n pointing outward, as the report format writes planes.
//
// A value type; thread-compatible.
#pragma once

#include <span>
#include <utility>

#include "base/status.h"
#include "geometry/pose.h"

namespace aex::geometry {

class Plane {
 public:
  // The plane z = 0 with normal +z.
  Plane() : n_(Vec3::UnitZ()), d_(0.0) {}

  // Normalizes `normal`. Errors: a zero, near-zero or non-finite normal, a non-finite offset.
  static Result<Plane> Create(const Vec3& normal, double offset);
  // The plane through `point` with the given normal (normalized).
  static Result<Plane> FromPointNormal(const Vec3& point, const Vec3& normal);
  // Newell's method (reference eqs. 4.1-4.3) over the polygon p0, p1, ..., pN-1 taken in
  // order and closed: n_x = sum (y_i - y_i+1)(z_i + z_i+1), and cyclically for n_y, n_z; the
  // plane passes through the centroid. The normal follows the right-hand rule about the
  // order of the points. Needs three or more points that are not all collinear.
  static Result<Plane> FromPoints(std::span<const Vec3> points);

  const Vec3& normal() const { return n_; }
  double offset() const { return d_; }

  // n·x - offset: positive outside (the side the normal points to), negative inside.
  double SignedDistance(const Vec3& x) const { return n_.dot(x) - d_; }
  Vec3 Project(const Vec3& x) const { return x - SignedDistance(x) * n_; }
  // The same plane with the opposite normal.
  Plane Flipped() const;
  // The plane expressed in the parent frame of `parent_T_plane_frame`.
  Plane Transformed(const Pose& parent_T_plane_frame) const;
  // Angle between the normals, radians in [0, pi].
  double AngleTo(const Plane& other) const;

 private:
  Plane(const Vec3& unit_normal, double offset) : n_(unit_normal), d_(offset) {}
  Vec3 n_;
  double d_;
};

// Newell's normal of a closed polygon (not normalized): its length is twice the area of the
// polygon projected on the plane, so a length near zero means collinear or coincident points.
Vec3 NewellNormal(std::span<const Vec3> points);

// Two unit vectors u, v in the plane with normal `normal` (unit), so that (u, v, normal) is a
// right-handed orthonormal frame.
std::pair<Vec3, Vec3> PlaneBasis(const Vec3& normal);

}  // namespace aex::geometry
