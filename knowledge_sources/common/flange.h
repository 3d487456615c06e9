// Where to put the flange so that a sensor on it looks the way a mechanism wants.
#pragma once

#include "geometry/pose.h"

namespace aex::knowledge_sources {

// The flange pose that puts the sensor's frame origin (a laser's window, a pad's centre) at
// `window` with the sensor's +z along `beam` (unit, robot frame: the beam, or the pad's press
// direction), given the calibrated flange_T_sensor.
geometry::Pose FlangeFor(const geometry::Pose& flange_T_sensor, const geometry::Vec3& window,
                         const geometry::Vec3& beam);

}  // namespace aex::knowledge_sources
