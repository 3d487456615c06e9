// Pose: a rigid transform (rotation + translation) that takes coordinates in a child frame
// to coordinates in its parent frame: p_parent = R * p_child + t.
//
// A value type; thread-compatible. Rotations are kept as unit quaternions and renormalized
// after composition, so long chains do not drift away from SO(3).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace aex::geometry {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;

class Pose {
 public:
  // The identity.
  Pose() : q_(Eigen::Quaterniond::Identity()), t_(Vec3::Zero()) {}
  Pose(const Eigen::Quaterniond& rotation, const Vec3& translation);
  Pose(const Mat3& rotation, const Vec3& translation);

  static Pose Identity() { return Pose(); }
  static Pose Translation(const Vec3& t) { return Pose(Eigen::Quaterniond::Identity(), t); }
  // Roll, pitch, yaw in radians; R = Rz(yaw) * Ry(pitch) * Rx(roll) (the scene format's
  // convention).
  static Pose FromRpy(const Vec3& position, double roll, double pitch, double yaw);
  // From a 4x4 homogeneous matrix whose upper-left block is a rotation.
  static Pose FromMatrix(const Mat4& m);

  const Eigen::Quaterniond& rotation() const { return q_; }
  Mat3 rotation_matrix() const { return q_.toRotationMatrix(); }
  const Vec3& translation() const { return t_; }
  Mat4 matrix() const;

  // Roll, pitch, yaw (radians) with R = Rz(yaw) * Ry(pitch) * Rx(roll); pitch in [-pi/2, pi/2].
  Vec3 rpy() const;

  // this * other: first `other`, then this (frame chaining: parent_T_child * child_T_grandchild).
  Pose operator*(const Pose& other) const;
  // Transforms a point from the child frame into the parent frame.
  Vec3 operator*(const Vec3& point) const { return q_ * point + t_; }
  // Rotates a direction (no translation).
  Vec3 Rotate(const Vec3& direction) const { return q_ * direction; }
  Pose Inverse() const;

  // Distance between translations and angle (radians) between rotations.
  double TranslationDistance(const Pose& other) const;
  double RotationAngle(const Pose& other) const;
  bool IsApprox(const Pose& other, double tolerance = 1e-9) const;

  std::string ToString() const;

 private:
  Eigen::Quaterniond q_;
  Vec3 t_;
};

}  // namespace aex::geometry
