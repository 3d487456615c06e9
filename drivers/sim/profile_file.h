// rules/sensor_profiles.json read and its shape checked (the objects 'robot' and 'sensors', each
// sensor an object of profile keys), for the scene loader and the profiles. Internal to
// drivers/sim.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "base/status.h"

namespace aex::drivers::sim {

Result<nlohmann::json> ReadProfiles(const std::string& path);

}  // namespace aex::drivers::sim
