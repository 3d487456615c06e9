// The simulated devices' settings: rules/sensor_profiles.json with a scene's overrides.
#pragma once

#include <map>
#include <string>

#include "base/status.h"
#include "drivers/sim/scene.h"

namespace aex::drivers::sim {

class Profiles {
 public:
  // Reads the profiles file and applies the scene's robot and sensor overrides.
  static Result<Profiles> Load(const std::string& path, const Scene& scene);

  // A setting; asking for one that the profiles do not have is a bug (asserted), since scene
  // keys are checked against the same file.
  double robot(const std::string& key) const;
  double sensor(const std::string& sensor, const std::string& key) const;

 private:
  std::map<std::string, double> robot_;
  std::map<std::string, std::map<std::string, double>> sensors_;
};

}  // namespace aex::drivers::sim
