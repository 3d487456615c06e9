#include "daemon/sim_random.h"

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "drivers/sim/profiles.h"
#include "drivers/sim/reachability.h"

namespace aex::daemon {

using namespace aex::drivers::sim;

Result<std::string> DescribeReachability(const std::string& scene_text, const std::string& name,
                                         const std::string& rules_dir) {
  const std::string profiles_path = rules_dir + "/sensor_profiles.json";
  Result<ProfileKeys> keys = LoadProfileKeys(profiles_path);
  if (!keys.ok()) return keys.status();
  Result<Scene> scene = ParseScene(scene_text, name, *keys);
  if (!scene.ok()) return scene.status();
  Result<Profiles> profiles = Profiles::Load(profiles_path, *scene);
  if (!profiles.ok()) return profiles.status();
  Result<std::vector<ObjectReach>> reach = Reachability(*scene, *profiles);
  if (!reach.ok()) return reach.status();
  std::ostringstream s;
  s << scene->name << ": " << reach->size() << " objects\n";
  for (const ObjectReach& o : *reach) {
    s << "  " << o.id << ": " << o.faces.size() << " faces, " << o.reachable << " reachable\n";
    for (const FaceReach& f : o.faces) {
      if (f.reachable) continue;
      char normal[64];
      std::snprintf(normal, sizeof normal, "(%.2f, %.2f, %.2f)", f.normal.x(), f.normal.y(),
                    f.normal.z());
      s << "    face " << normal << ", " << std::lround(f.area_m2 * 1e6) << " mm2: " << f.limit
        << "\n";
    }
  }
  return s.str();
}

Result<std::string> WriteRandomScene(const RandomSceneOptions& options, const std::string& out,
                                     const std::string& rules_dir) {
  Result<ProfileKeys> keys = LoadProfileKeys(rules_dir + "/sensor_profiles.json");
  if (!keys.ok()) return keys.status();
  Result<std::string> text = RandomSceneJson(options, *keys);
  if (!text.ok()) return text.status();
  if (out == "-") {
    std::cout << *text;
  } else {
    std::ofstream f(out);
    f << *text;
    if (!f) return IoError(out + ": cannot write the scene");
  }
  Result<std::string> summary = DescribeReachability(*text, out, rules_dir);
  if (!summary.ok()) return summary.status();
  return *summary + (out == "-" ? "" : "written to " + out + "\n");
}

}  // namespace aex::daemon
