// The generality report: explorations of generated scenes (`aexd sim random`), each object's
// model against its truth, by kind.
//
//   build/bin/generality [--objects N] [--first-seed S] [--kind convex|concave|both]
//                        [--noise-seeds K] [--list]
//
// Scenes of the kind (both: convex and concave by turns) from seed S on, until N objects
// (200 by default) were explored, each with `aexd explore`'s engine in auto mode on the default
// sensor profile. Prints the share of objects whose surfaces, vertices and parallel pairs are
// exact (of those whose faces are all reachable, the one on the table aside), the distributions
// of the normal error, the vertex error and the volume overlap, and the actions and robot time
// per object; --list prints every object. --noise-seeds K explores each scene K times, the
// sensors' noise, the arm's repeatability and the calibration drawn anew each time (the scene's
// seed), so that a change is judged on K times as many explorations, not on one draw of the
// noise. The seeds from 1000 on are the ones looked at while
// tuning; the sample test (tests/exploration/) keeps others aside.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "daemon/explore.h"
#include "drivers/sim/profiles.h"
#include "drivers/sim/random_scene.h"
#include "drivers/sim/reachability.h"

namespace {

using aex::Result;
using nlohmann::json;
namespace sim = aex::drivers::sim;

const std::string kRules = std::string(AEX_SOURCE_DIR) + "/rules";

struct Row {
  std::string kind, scene, id, category;
  bool exact = false, all_reachable = true, found = false, modelled = false;
  int surfaces = 0, truth_surfaces = 0, vertices = 0, truth_vertices = 0;
  double normal_mean = 0, normal_max = 0, vertex_rms = 0, iou = 0;
};

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  int objects = 200;
  uint64_t seed = 1000;
  std::string kinds = "both";
  bool list = false;
  int noise_seeds = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--list") {
      list = true;
    } else if (i + 1 < argc && a == "--objects") {
      objects = std::max(1, std::atoi(argv[++i]));
    } else if (i + 1 < argc && a == "--first-seed") {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (i + 1 < argc && a == "--kind") {
      kinds = argv[++i];
    } else if (i + 1 < argc && a == "--noise-seeds") {
      noise_seeds = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr,
                   "usage: generality [--objects N] [--first-seed S] "
                   "[--kind convex|concave|both] [--noise-seeds K] [--list]\n");
      return 2;
    }
  }
  const std::string dir = std::filesystem::temp_directory_path() / "aex-generality";
  std::filesystem::create_directories(dir);
  Result<sim::ProfileKeys> keys = sim::LoadProfileKeys(kRules + "/sensor_profiles.json");
  if (!keys.ok()) {
    std::fprintf(stderr, "%s\n", keys.status().message().c_str());
    return 1;
  }
  const uint64_t first_seed = seed;
  std::vector<Row> rows;
  std::map<std::string, double> actions, robot_s;
  int scene_objects = 0;
  for (int turn = 0; scene_objects < objects; ++turn, ++seed) {
    const std::string kind = kinds == "both" ? (turn % 2 == 0 ? "convex" : "concave") : kinds;
    sim::RandomSceneOptions options;
    options.seed = seed;
    options.kind = *sim::ParseRandomKind(kind);
    Result<std::string> text = sim::RandomSceneJson(options, *keys);
    if (!text.ok()) {
      std::fprintf(stderr, "%s\n", text.status().message().c_str());
      return 1;
    }
    for (int draw = 0; draw < noise_seeds; ++draw) {
      if (draw > 0) {
        json j = json::parse(*text);
        j["seed"] = seed + 1000000ull * static_cast<uint64_t>(draw);
        *text = j.dump(1);
      }
      const std::string path = dir + "/scene.json";
      std::ofstream(path) << *text;
      Result<sim::Scene> scene = sim::ParseScene(*text, path, *keys);
      Result<sim::Profiles> profiles =
          sim::Profiles::Load(kRules + "/sensor_profiles.json", *scene);
      Result<std::vector<sim::ObjectReach>> reach = sim::Reachability(*scene, *profiles);
      aex::daemon::ExploreOptions explore;
      explore.scene_path = path;
      explore.rules_dir = kRules;
      explore.plugin_dir = AEX_PLUGIN_DIR;
      Result<aex::daemon::ExploreResult> result = aex::daemon::Explore(explore);
      if (!result.ok() || !reach.ok()) {
        std::fprintf(stderr, "seed %llu: %s\n", static_cast<unsigned long long>(seed),
                     (result.ok() ? reach.status() : result.status()).message().c_str());
        return 1;
      }
      const json report = json::parse(result->report_json);
      std::map<std::string, Row> by_truth;
      for (const sim::ObjectReach& o : *reach) {
        Row r;
        r.kind = kind;
        r.scene = scene->name;
        r.id = o.id;
        for (const sim::FaceReach& f : o.faces)
          r.all_reachable = r.all_reachable && (f.reachable || f.limit == "it rests on the table");
        by_truth[o.id] = r;
      }
      for (const json& o : report["objects"]) {
        if (!o.contains("truth") || o["truth"].is_null()) continue;
        Row& r = by_truth[o["truth"]["id"].get<std::string>()];
        if (r.found) continue;  // a second model of one object: the first counts
        r.found = true;
        r.category = o["category"];
        const json& f = o["features"];
        const json& t = o["truth"]["features"];
        if (!o["truth"].contains("errors")) {  // no solid model: nothing to compare
          r.category += " (no model)";
          continue;
        }
        r.modelled = true;
        const json& e = o["truth"]["errors"];
        r.surfaces = f.value("surfaces", 0);
        r.vertices = f.value("vertices", 0);
        r.truth_surfaces = t["surfaces"];
        r.truth_vertices = t["vertices"];
        r.exact = f.value("surfaces", -1) == t["surfaces"] &&
                  f.value("vertices", -1) == t["vertices"] &&
                  f.value("parallel_pairs", -1) == t["parallel_pairs"];
        r.normal_mean = e.value("normal_deg_mean", 0.0);
        r.normal_max = e.value("normal_deg_max", 0.0);
        r.vertex_rms = e.value("vertex_mm_rms", 0.0);
        r.iou = e.value("volume_iou", 0.0);
      }
      for (auto& [id, r] : by_truth) rows.push_back(r);
      if (draw == 0) scene_objects += static_cast<int>(by_truth.size());
      actions[kind] += report["actions"]["total"].get<double>();
      robot_s[kind] += report["time"]["robot_s"].get<double>();
    }
  }
  if (list) {
    std::printf("%-22s %-22s %-9s %5s %9s %9s %7s %7s %7s %6s\n", "scene", "object", "category",
                "exact", "surfaces", "vertices", "n mean", "n max", "v rms", "iou");
    for (const Row& r : rows) {
      std::printf("%-22s %-22s %-9s %5s %4d/%-4d %4d/%-4d %7.2f %7.2f %7.2f %6.3f%s\n",
                  r.scene.c_str(), r.id.c_str(), r.found ? r.category.c_str() : "MISSED",
                  r.exact ? "yes" : "no", r.surfaces, r.truth_surfaces, r.vertices,
                  r.truth_vertices, r.normal_mean, r.normal_max, r.vertex_rms, r.iou,
                  r.all_reachable ? "" : "  (a face unreachable)");
    }
    std::printf("\n");
  }
  std::printf(
      "generality: %zu objects of the scenes of seeds %llu to %llu, %d draw%s of the noise\n\n",
      rows.size() / noise_seeds, static_cast<unsigned long long>(first_seed),
      static_cast<unsigned long long>(seed - 1), noise_seeds, noise_seeds > 1 ? "s" : "");
  std::printf("%-8s %7s %8s %8s %9s %12s %12s %12s %10s %10s\n", "kind", "objects", "unmodelled",
              "exact", "over 3 deg", "normal mean", "vertex rms", "iou", "actions", "robot s");
  std::printf("%-8s %7s %8s %8s %9s %12s %12s %12s %10s %10s\n", "", "", "", "", "", "med/p90 deg",
              "med/p90 mm", "med/p10", "/object", "/object");
  for (const std::string kind : {"convex", "concave"}) {
    std::vector<double> normal, vertex, iou;
    int n = 0, missed = 0, exact = 0, reachable = 0, over3 = 0;
    for (const Row& r : rows) {
      if (r.kind != kind) continue;
      ++n;
      if (!r.found || !r.modelled) {
        ++missed;
        continue;
      }
      reachable += r.all_reachable;
      exact += r.exact && r.all_reachable;
      over3 += r.normal_max > 3;
      normal.push_back(r.normal_mean);
      vertex.push_back(r.vertex_rms);
      iou.push_back(r.iou);
    }
    if (n == 0) continue;
    std::printf("%-8s %7d %8d %7.0f%% %9d %5.2f/%-6.2f %5.2f/%-6.2f %5.3f/%-6.3f %10.1f %10.0f\n",
                kind.c_str(), n, missed, reachable > 0 ? 100.0 * exact / reachable : 0.0, over3,
                Quantile(normal, 0.5), Quantile(normal, 0.9), Quantile(vertex, 0.5),
                Quantile(vertex, 0.9), Quantile(iou, 0.5), Quantile(iou, 0.1), actions[kind] / n,
                robot_s[kind] / n);
  }
  std::printf(
      "\nexact: surfaces, vertices and parallel pairs as the truth's, of the objects whose "
      "faces are all reachable; over 3 deg: objects with a normal error above 3 deg\n");
  return 0;
}
