// Where to put the flange so that a sensor on it looks the way a mechanism wants.
#pragma once

#include <string>

#include "blackboard/action_batch.h"
#include "drivers/devices.h"
#include "geometry/pose.h"

namespace aex::knowledge_sources {

// The flange pose that puts the sensor's frame origin (a laser's window, a pad's centre) at
// `window` with the sensor's +z along `beam` (unit, robot frame: the beam, or the pad's press
// direction), given the calibrated flange_T_sensor.
geometry::Pose FlangeFor(const geometry::Pose& flange_T_sensor, const geometry::Vec3& window,
                         const geometry::Vec3& beam);
// The same with the sensor's +x as near `x_axis` as a frame with +z along `beam` allows (a
// pad's long side along an edge).
geometry::Pose FlangeFor(const geometry::Pose& flange_T_sensor, const geometry::Vec3& window,
                         const geometry::Vec3& beam, const geometry::Vec3& x_axis);

// A sensor on the arm, the arm, the sensor's calibrated mount, and the robot time when the
// action began.
template <typename Sensor>
struct Mounted {
  Sensor* sensor = nullptr;
  drivers::Arm* arm = nullptr;
  geometry::Pose mount;
  double start_time = 0;
  // The robot time the action has taken so far, into the batch.
  void SetTime(blackboard::ActionBatch* batch) const {
    batch->set_robot_time_s(arm->RobotTimeS() - start_time);
  }
};

// Fails the batch ("sensor failed: no <what> in this cell", or the mount's error) when the
// sensor or the arm is missing.
template <typename Sensor>
bool OpenMounted(Sensor* sensor, drivers::Arm* arm, const std::string& mount_name,
                 const std::string& what, blackboard::ActionBatch* batch, Mounted<Sensor>* out) {
  if (sensor == nullptr || arm == nullptr) {
    batch->Fail(blackboard::FailureKind::kSensorFault,
                "sensor failed: no " + what + " in this cell");
    return false;
  }
  Result<geometry::Pose> mount = arm->Mount(mount_name);
  if (!mount.ok()) {
    batch->Fail(blackboard::FailureKind::kSensorFault,
                "sensor failed: " + mount.status().message());
    return false;
  }
  *out = Mounted<Sensor>{sensor, arm, *mount, arm->RobotTimeS()};
  return true;
}

}  // namespace aex::knowledge_sources
