// The generality report: explorations of generated scenes (`aexd sim random`), each object's
// model against its truth, by kind.
//
//   build/bin/generality [--objects N] [--first-seed S] [--kind convex|concave|both]
//                        [--noise-seeds K] [--first-draw D] [--list]
//
// Scenes of the kind (both: convex and concave by turns) from seed S on, until N objects
// (200 by default) were explored, each with `aexd explore`'s engine in auto mode on the default
// sensor profile. Prints the share of objects whose surfaces, vertices and parallel pairs are
// exact (of those whose faces are all reachable, the one on the table aside; one the exploration
// gave no model counts as not exact), how many objects the reports had beyond one per object of
// the truth (an object seen as two, or what is none), the distributions
// of the normal error, the vertex error and the volume overlap, and the actions and robot time
// per object; --list prints every object. --noise-seeds K explores each scene K times, the
// sensors' noise, the arm's repeatability and the calibration drawn anew each time (the scene's
// seed), so that a change is judged on K times as many explorations, not on one draw of the
// noise; --first-draw D takes draws D to D + K - 1 (more draws of a run already made). The
// seeds from 1000 on are the ones looked at while
// tuning, those from 5000 on are held out, and the sample test (tests/evidence/generated_test.cc)
// keeps those from 9000 on aside.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "evidence/generated.h"

namespace {

namespace sim = aex::drivers::sim;
using aex::evidence::GeneratedObject;

struct Row : GeneratedObject {
  std::string kind;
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
  int noise_seeds = 1, first_draw = 0;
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
    } else if (i + 1 < argc && a == "--first-draw") {
      first_draw = std::max(0, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr,
                   "usage: generality [--objects N] [--first-seed S] "
                   "[--kind convex|concave|both] [--noise-seeds K] [--first-draw D] [--list]\n");
      return 2;
    }
  }
  const std::string dir = std::filesystem::temp_directory_path() / "aex-generality";
  aex::evidence::Paths paths;
  paths.source_dir = AEX_SOURCE_DIR;
  paths.plugin_dir = AEX_PLUGIN_DIR;
  const uint64_t first_seed = seed;
  std::vector<Row> rows;
  std::map<std::string, double> actions, robot_s;
  std::map<std::string, int> extra;
  int scene_objects = 0;
  for (int turn = 0; scene_objects < objects; ++turn, ++seed) {
    const std::string kind = kinds == "both" ? (turn % 2 == 0 ? "convex" : "concave") : kinds;
    for (int draw = first_draw; draw < first_draw + noise_seeds; ++draw) {
      aex::evidence::GeneratedOptions options;
      options.kind = *sim::ParseRandomKind(kind);
      options.seed = seed;
      options.draw = draw;
      options.work_dir = dir;
      aex::Result<aex::evidence::GeneratedRun> run = ExploreGenerated(paths, options);
      if (!run.ok()) {
        std::fprintf(stderr, "seed %llu: %s\n", static_cast<unsigned long long>(seed),
                     run.status().message().c_str());
        return 1;
      }
      for (const GeneratedObject& o : run->objects) {
        rows.push_back(Row{o, kind});
        if (o.found && !o.modelled) rows.back().category += " (no model)";
      }
      if (draw == first_draw) scene_objects += static_cast<int>(run->objects.size());
      extra[kind] += run->extra_objects;
      actions[kind] += run->actions;
      robot_s[kind] += run->robot_s;
    }
  }
  if (list) {
    std::printf("%-22s %-22s %-9s %5s %9s %9s %7s %7s %7s %6s\n", "scene", "object", "category",
                "exact", "surfaces", "vertices", "n mean", "n max", "v rms", "iou");
    for (const Row& r : rows) {
      std::printf("%-22s %-22s %-9s %5s %4d/%-4d %4d/%-4d %7.2f %7.2f %7.2f %6.3f%s\n",
                  r.scene.c_str(), r.id.c_str(), r.found ? r.category.c_str() : "MISSED",
                  r.exact ? "yes" : "no", r.surfaces, r.truth_surfaces, r.vertices,
                  r.truth_vertices, r.normal_mean_deg, r.normal_max_deg, r.vertex_rms_mm, r.iou,
                  r.all_reachable ? "" : "  (a face unreachable)");
    }
    std::printf("\n");
  }
  std::printf(
      "generality: %zu objects of the scenes of seeds %llu to %llu, %d draw%s of the noise\n\n",
      rows.size() / noise_seeds, static_cast<unsigned long long>(first_seed),
      static_cast<unsigned long long>(seed - 1), noise_seeds, noise_seeds > 1 ? "s" : "");
  std::printf("%-8s %7s %8s %6s %8s %9s %12s %12s %12s %10s %10s\n", "kind", "objects",
              "unmodelled", "extra", "exact", "over 3 deg", "normal mean", "vertex rms", "iou",
              "actions", "robot s");
  std::printf("%-8s %7s %8s %6s %8s %9s %12s %12s %12s %10s %10s\n", "", "", "", "", "", "",
              "med/p90 deg", "med/p90 mm", "med/p10", "/object", "/object");
  for (const std::string kind : {"convex", "concave"}) {
    std::vector<double> normal, vertex, iou;
    int n = 0, missed = 0, exact = 0, reachable = 0, over3 = 0;
    for (const Row& r : rows) {
      if (r.kind != kind) continue;
      ++n;
      reachable += r.all_reachable;
      if (!r.found || !r.modelled) {
        ++missed;
        continue;
      }
      exact += r.exact && r.all_reachable;
      over3 += r.normal_max_deg > 3;
      normal.push_back(r.normal_mean_deg);
      vertex.push_back(r.vertex_rms_mm);
      iou.push_back(r.iou);
    }
    if (n == 0) continue;
    std::printf(
        "%-8s %7d %8d %6d %7.0f%% %9d %5.2f/%-6.2f %5.2f/%-6.2f %5.3f/%-6.3f %10.1f %10.0f\n",
        kind.c_str(), n, missed, extra[kind], reachable > 0 ? 100.0 * exact / reachable : 0.0,
        over3, Quantile(normal, 0.5), Quantile(normal, 0.9), Quantile(vertex, 0.5),
        Quantile(vertex, 0.9), Quantile(iou, 0.5), Quantile(iou, 0.1), actions[kind] / n,
        robot_s[kind] / n);
  }
  std::printf(
      "\nexact: surfaces, vertices and parallel pairs as the truth's, of the objects whose "
      "faces are all reachable (one with no model is not); extra: objects of the reports beyond "
      "one per object of the truth (an object seen as two, or what is no object); over 3 deg: "
      "objects with a normal error above 3 deg\n");
  return 0;
}
