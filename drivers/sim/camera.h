// SimCamera: a pinhole camera at a fixed pose over the workspace, looking straight down
// (512 x 480 by default). Lambertian shading of each object's albedo (the table's is 0.3)
// under a light from above, scaled by the scene's lighting; cast shadows when the profile says
// so; grey-level noise. Lighting 0 leaves only noise. The calibration it reports (extrinsics)
// is off from the truth by the profile's calibration error.
#pragma once

#include <random>

#include "drivers/devices.h"
#include "drivers/sim/faults.h"
#include "drivers/sim/profiles.h"
#include "drivers/sim/world.h"

namespace aex::drivers::sim {

class SimCamera final : public Camera {
 public:
  SimCamera(const World* world, const Profiles& profiles, double* robot_time_s);

  Result<CameraFrame> Capture() override;
  Health health() const override { return faults_.health(); }

  const Pose& true_pose() const { return true_pose_; }

 private:
  const World* world_;
  Intrinsics intrinsics_;
  Pose true_pose_, reported_pose_;
  double noise_, lighting_;
  bool shadows_;
  Vec3 light_;
  DeviceFaults faults_;
  std::mt19937_64 rng_;
  double* robot_time_s_;
};

}  // namespace aex::drivers::sim
