// SimTactilePad and SimForceTorque: the contact sensors of the simulated workcell.
//
// The pad (the reference's Lord LTS-210, 10 x 16 taxels at the profile's pitch) is lowered
// along its normal from the given flange pose until the taxels' springs carry the requested
// force; each taxel's pressure is how far it presses into the object over the full-scale
// depth (saturating at 1), blurred into its neighbours (cross-talk), with noise and dead
// taxels. A tilted pad touches first along one side, as a real one does. Compliant objects
// give way, so the same force presses deeper.
//
// The wrist sensor reads the reaction of the tool's contact in its own frame: the normal force
// along the surface normal plus friction (up to mu times it) opposing the slide when the tool
// does not push straight into the surface, so the force-derived normal tilts by up to atan(mu);
// per-axis scale factors that only a calibration reveals; noise.
#pragma once

#include <random>

#include "drivers/devices.h"
#include "drivers/sim/arm.h"
#include "drivers/sim/faults.h"
#include "drivers/sim/profiles.h"
#include "drivers/sim/world.h"

namespace aex::drivers::sim {

class SimTactilePad final : public TactilePad {
 public:
  SimTactilePad(World* world, SimArm* arm, const Profiles& profiles);
  Result<TactileImprint> Press(const Pose& flange_pose, double force_n) override;
  Health health() const override { return faults_.health(); }

 private:
  World* world_;
  SimArm* arm_;
  int rows_, cols_;
  double pitch_, full_scale_, noise_, crosstalk_, press_time_;
  std::vector<char> dead_;
  DeviceFaults faults_;
  std::mt19937_64 rng_;
};

class SimForceTorque final : public ForceTorqueSensor {
 public:
  SimForceTorque(const World* world, const SimArm* arm, const Profiles& profiles);
  Result<Wrench> Read() override;
  Health health() const override { return faults_.health(); }

  // The true reaction force on the tool in the robot frame, without scale errors or noise.
  Vec3 TrueForce() const;

 private:
  const World* world_;
  const SimArm* arm_;
  Vec3 scale_;
  double noise_n_, noise_nm_, mu_;
  DeviceFaults faults_;
  mutable std::mt19937_64 rng_;
};

}  // namespace aex::drivers::sim
