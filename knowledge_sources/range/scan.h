// What every range knowledge source does to take readings: place the beam (the flange pose
// that puts the sensor's window at a point with the beam along a direction), take a point, a
// line or a grid through the driver, keep the raw readings as an observation, and turn a
// driver error into a reason a person can act on.
//
// Functions of the devices passed in; used from the exploration thread.
#pragma once

#include <string>
#include <vector>

#include "blackboard/records.h"
#include "blackboard/state.h"
#include "drivers/devices.h"
#include "knowledge_sources/common/flange.h"
#include "knowledge_sources/common/retry.h"

namespace aex::knowledge_sources::range {

// The raw readings as a "range_scan" observation (JSON: one [x, y, z] or null per reading).
blackboard::Observation ScanObservation(const std::vector<drivers::RangeReading>& readings,
                                        const std::string& kind, const std::string& meta_json);

// A line of readings with the beam straight down, the window at height `window_z`, from
// (a.x, a.y) to (b.x, b.y).
struct Profile {
  std::vector<drivers::RangeReading> readings;
  double length_m = 0;
  // The valid readings as (distance along the line, height z), in order.
  std::vector<geometry::Vec2> Heights() const;
  // The valid readings' points, in the same order.
  std::vector<geometry::Vec3> Points() const;
};
Result<Profile> ScanDown(drivers::RangeSensor& laser, const geometry::Pose& flange_T_sensor,
                         const geometry::Vec2& a, const geometry::Vec2& b, double window_z,
                         int samples);

// The window height for looking down at an object whose top may be up to `top_z` with the
// table at `table_z`: both within the 60-140 mm range when they can be.
double WindowHeight(double table_z, double top_z);

}  // namespace aex::knowledge_sources::range
