#include "evidence/generated.h"

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "drivers/sim/profiles.h"
#include "drivers/sim/reachability.h"
#include "drivers/sim/scene.h"

namespace aex::evidence {

namespace sim = aex::drivers::sim;
using nlohmann::json;

Result<GeneratedRun> ExploreGenerated(const Paths& paths, const GeneratedOptions& options) {
  const std::string profiles_path = paths.rules_dir() + "/sensor_profiles.json";
  Result<sim::ProfileKeys> keys = sim::LoadProfileKeys(profiles_path);
  if (!keys.ok()) return keys.status();
  sim::RandomSceneOptions random;
  random.seed = options.seed;
  random.kind = options.kind;
  Result<std::string> text = sim::RandomSceneJson(random, *keys);
  if (!text.ok()) return text.status();
  if (options.draw > 0) {
    json j = json::parse(*text);
    j["seed"] = options.seed + 1000000ull * static_cast<uint64_t>(options.draw);
    *text = j.dump(1);
  }
  std::error_code ignored;
  std::filesystem::create_directories(options.work_dir, ignored);
  const std::string path = options.work_dir + "/scene.json";
  AEX_RETURN_IF_ERROR(WriteScene(json::parse(*text), path));
  Result<sim::Scene> scene = sim::ParseScene(*text, path, *keys);
  if (!scene.ok()) return scene.status();
  Result<sim::Profiles> profiles = sim::Profiles::Load(profiles_path, *scene);
  if (!profiles.ok()) return profiles.status();
  Result<std::vector<sim::ObjectReach>> reach = sim::Reachability(*scene, *profiles);
  if (!reach.ok()) return reach.status();
  RunOptions run_options;
  run_options.scene_path = path;
  Result<Run> run = RunScene(paths, run_options);
  if (!run.ok()) return run.status();

  GeneratedRun out;
  std::map<std::string, size_t> index;
  for (const sim::ObjectReach& o : *reach) {
    GeneratedObject g;
    g.scene = scene->name;
    g.id = o.id;
    for (const sim::FaceReach& f : o.faces)
      g.all_reachable = g.all_reachable && (f.reachable || f.limit == "it rests on the table");
    index[o.id] = out.objects.size();
    out.objects.push_back(g);
  }
  for (const json& o : run->report["objects"]) {
    const auto at = o.contains("truth") && o["truth"].is_object()
                        ? index.find(o["truth"].value("id", ""))
                        : index.end();
    if (at == index.end()) {
      ++out.extra_objects;
      continue;
    }
    GeneratedObject& g = out.objects[at->second];
    if (g.found) {  // a second model of one object: the first counts
      ++out.extra_objects;
      continue;
    }
    g.found = true;
    g.category = o.value("category", "");
    if (!o["truth"].contains("errors")) continue;  // no solid model: nothing to compare
    g.modelled = true;
    const json& f = o["features"];
    const json& t = o["truth"]["features"];
    const json& e = o["truth"]["errors"];
    g.surfaces = f.value("surfaces", 0);
    g.vertices = f.value("vertices", 0);
    g.truth_surfaces = t.value("surfaces", 0);
    g.truth_vertices = t.value("vertices", 0);
    g.exact = f.value("surfaces", -1) == t.value("surfaces", -2) &&
              f.value("vertices", -1) == t.value("vertices", -2) &&
              f.value("parallel_pairs", -1) == t.value("parallel_pairs", -2);
    g.normal_mean_deg = e.value("normal_deg_mean", 0.0);
    g.normal_max_deg = e.value("normal_deg_max", 0.0);
    g.vertex_rms_mm = e.value("vertex_mm_rms", 0.0);
    g.iou = e.value("volume_iou", 0.0);
  }
  out.actions = run->report["actions"].value("total", 0.0);
  out.robot_s = run->report["time"].value("robot_s", 0.0);
  return out;
}

}  // namespace aex::evidence
