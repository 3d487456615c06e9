#include "knowledge_sources/common/flange.h"

#include <Eigen/Geometry>

namespace aex::knowledge_sources {

using geometry::Pose;
using geometry::Vec3;

Pose FlangeFor(const Pose& flange_T_sensor, const Vec3& window, const Vec3& beam) {
  // The base rotation turns the sensor's +z onto the beam; straight down is the rpy (pi, 0, 0)
  // pose, and any other beam is that pose tilted the shortest way.
  const Pose down = Pose::FromRpy(Vec3::Zero(), M_PI, 0, 0);
  const Eigen::Quaterniond tilt =
      Eigen::Quaterniond::FromTwoVectors(-Vec3::UnitZ(), beam.normalized());
  const Eigen::Matrix3d base_R_sensor = tilt.toRotationMatrix() * down.rotation_matrix();
  const Eigen::Matrix3d base_R_flange =
      base_R_sensor * flange_T_sensor.rotation_matrix().transpose();
  return Pose(base_R_flange, window - base_R_flange * flange_T_sensor.translation());
}

Pose FlangeFor(const Pose& flange_T_sensor, const Vec3& window, const Vec3& beam,
               const Vec3& x_axis) {
  Eigen::Matrix3d base_R_sensor;
  const Vec3 z = beam.normalized();
  const Vec3 x = (x_axis - x_axis.dot(z) * z).normalized();
  base_R_sensor << x, z.cross(x), z;
  const Eigen::Matrix3d base_R_flange =
      base_R_sensor * flange_T_sensor.rotation_matrix().transpose();
  return Pose(base_R_flange, window - base_R_flange * flange_T_sensor.translation());
}

}  // namespace aex::knowledge_sources
