// Workcell: one simulated cell with all its devices, built from a scene — the world, the
// profiles, the arm and the four sensors wired to one another — for whoever drives a simulated
// exploration (aexd explore, tests). Not thread-safe, as the devices are not.
#pragma once

#include <memory>
#include <string>

#include "drivers/sim/arm.h"
#include "drivers/sim/camera.h"
#include "drivers/sim/range.h"
#include "drivers/sim/touch.h"

namespace aex::drivers::sim {

struct Workcell {
  // `profiles_path` is rules/sensor_profiles.json. Errors: a scene whose objects cannot be
  // built, or profiles that do not load.
  static Result<std::unique_ptr<Workcell>> Open(const Scene& scene,
                                                const std::string& profiles_path);

  // The health the sensor of that name reports ("vision", "range", "tactile", "force").
  Health SensorHealth(const std::string& sensor) const;

  Scene scene;
  std::unique_ptr<World> world;
  Profiles profiles;
  std::unique_ptr<SimArm> arm;
  std::unique_ptr<SimCamera> camera;
  std::unique_ptr<SimRange> laser;
  std::unique_ptr<SimTactilePad> pad;
  std::unique_ptr<SimForceTorque> wrist;
};

}  // namespace aex::drivers::sim
