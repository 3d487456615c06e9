#include "drivers/sim/profiles.h"

#include <cassert>
#include <fstream>
#include <nlohmann/json.hpp>

#include "drivers/sim/profile_file.h"

namespace aex::drivers::sim {

Result<Profiles> Profiles::Load(const std::string& path, const Scene& scene) {
  Result<nlohmann::json> read = ReadProfiles(path);
  if (!read.ok()) return read.status();
  const nlohmann::json& j = *read;
  Profiles p;
  for (auto it = j["robot"].begin(); it != j["robot"].end(); ++it) {
    if (it->is_number()) p.robot_[it.key()] = it->get<double>();
  }
  for (auto s = j["sensors"].begin(); s != j["sensors"].end(); ++s) {
    for (auto it = s->begin(); it != s->end(); ++it) {
      if (it->is_number()) p.sensors_[s.key()][it.key()] = it->get<double>();
    }
  }
  for (const auto& [k, v] : scene.robot) p.robot_[k] = v;
  for (const auto& [s, keys] : scene.sensors) {
    for (const auto& [k, v] : keys) p.sensors_[s][k] = v;
  }
  // Settings that are sane alone but not together.
  if (p.robot_["reach_min_m"] >= p.robot_["reach_max_m"]) {
    return InvalidArgument(
        scene.name + ": robot.reach_min_m (" + std::to_string(p.robot_["reach_min_m"]) +
        " m) must be below robot.reach_max_m (" + std::to_string(p.robot_["reach_max_m"]) + " m)");
  }
  return p;
}

double Profiles::robot(const std::string& key) const {
  auto it = robot_.find(key);
  assert(it != robot_.end() && "unknown robot profile key");
  return it == robot_.end() ? 0.0 : it->second;
}

double Profiles::sensor(const std::string& sensor, const std::string& key) const {
  auto s = sensors_.find(sensor);
  assert(s != sensors_.end() && "unknown sensor profile");
  if (s == sensors_.end()) return 0.0;
  auto it = s->second.find(key);
  assert(it != s->second.end() && "unknown sensor profile key");
  return it == s->second.end() ? 0.0 : it->second;
}

}  // namespace aex::drivers::sim
