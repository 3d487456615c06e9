// SimRange: the point laser range sensor (the reference's Keyence LB-70) on the flange: a beam
// along the sensor's +z that returns a distance between the standoff (60 mm) and the end of
// the measuring range (60 + 80 mm), with noise, a bias, quantisation, no return beyond range
// or at grazing incidence, dropouts (random, on edges, and injected), and a mount known only
// as calibrated. Each reading moves the arm to the pose first.
#pragma once

#include <random>

#include "drivers/devices.h"
#include "drivers/sim/arm.h"
#include "drivers/sim/faults.h"
#include "drivers/sim/profiles.h"
#include "drivers/sim/world.h"

namespace aex::drivers::sim {

class SimRange final : public RangeSensor {
 public:
  SimRange(const World* world, SimArm* arm, const Profiles& profiles);

  Result<RangeReading> Point(const Pose& flange_pose) override;
  Result<std::vector<RangeReading>> Line(const Pose& from, const Pose& to, int samples) override;
  Result<std::vector<RangeReading>> Grid(const Pose& corner, const Vec3& along_row,
                                         const Vec3& along_col, int rows, int cols) override;
  Health health() const override { return faults_.health(); }

  // One reading with the flange at `flange_pose`, without moving the arm (the arm is already
  // there, or sweeping through).
  RangeReading Read(const Pose& flange_pose);

 private:
  const World* world_;
  SimArm* arm_;
  double standoff_, range_, noise_, bias_, quantum_, max_incidence_rad_, dropout_, edge_zone_,
      sample_time_;
  DeviceFaults faults_;
  std::mt19937_64 rng_;
};

}  // namespace aex::drivers::sim
