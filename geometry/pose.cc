#include "geometry/pose.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace aex::geometry {

Pose::Pose(const Eigen::Quaterniond& rotation, const Vec3& translation)
    : q_(rotation.normalized()), t_(translation) {}

Pose::Pose(const Mat3& rotation, const Vec3& translation)
    : q_(Eigen::Quaterniond(rotation).normalized()), t_(translation) {}

Pose Pose::FromRpy(const Vec3& position, double roll, double pitch, double yaw) {
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Vec3::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                               Eigen::AngleAxisd(roll, Vec3::UnitX());
  return Pose(q, position);
}

Pose Pose::FromMatrix(const Mat4& m) {
  return Pose(Mat3(m.topLeftCorner<3, 3>()), Vec3(m.topRightCorner<3, 1>()));
}

Mat4 Pose::matrix() const {
  Mat4 m = Mat4::Identity();
  m.topLeftCorner<3, 3>() = rotation_matrix();
  m.topRightCorner<3, 1>() = t_;
  return m;
}

Vec3 Pose::rpy() const {
  const Mat3 r = rotation_matrix();
  // r(2,0) = -sin(pitch).
  const double sp = std::clamp(-r(2, 0), -1.0, 1.0);
  const double pitch = std::asin(sp);
  double roll, yaw;
  if (std::abs(sp) < 1.0 - 1e-12) {
    roll = std::atan2(r(2, 1), r(2, 2));
    yaw = std::atan2(r(1, 0), r(0, 0));
  } else {  // gimbal lock: only roll - yaw (or roll + yaw) is defined; put it all in yaw.
    roll = 0.0;
    yaw = std::atan2(-r(0, 1), r(1, 1));
  }
  return Vec3(roll, pitch, yaw);
}

Pose Pose::operator*(const Pose& other) const { return Pose(q_ * other.q_, q_ * other.t_ + t_); }

Pose Pose::Inverse() const {
  const Eigen::Quaterniond qi = q_.conjugate();
  return Pose(qi, -(qi * t_));
}

double Pose::TranslationDistance(const Pose& other) const { return (t_ - other.t_).norm(); }

double Pose::RotationAngle(const Pose& other) const { return q_.angularDistance(other.q_); }

bool Pose::IsApprox(const Pose& other, double tolerance) const {
  return TranslationDistance(other) <= tolerance && RotationAngle(other) <= tolerance;
}

std::string Pose::ToString() const {
  std::ostringstream out;
  const Vec3 a = rpy();
  out << "Pose(t=[" << t_.x() << ", " << t_.y() << ", " << t_.z() << "], rpy=[" << a.x() << ", "
      << a.y() << ", " << a.z() << "])";
  return out.str();
}

}  // namespace aex::geometry
