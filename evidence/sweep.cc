#include "evidence/sweep.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "drivers/sim/random_scene.h"
#include "drivers/sim/scene.h"
#include "evidence/format.h"
#include "evidence/pictures.h"
#include "exploration/report.h"

namespace aex::evidence {

namespace {

using nlohmann::json;
namespace sim = aex::drivers::sim;

// What the sweep scales: each sensor's noise and calibration errors, the arm's repeatability.
const std::map<std::string, std::vector<std::string>> kScaled = {
    {"vision", {"grey_noise", "calibration_m", "calibration_deg"}},
    {"range", {"noise_m", "bias_m", "calibration_m", "calibration_deg"}},
    {"force", {"noise_n", "noise_nm", "calibration_m", "calibration_deg"}},
    {"tactile", {"noise", "calibration_m", "calibration_deg"}}};

struct Outcome {
  bool modelled = false, exact = false;
  double normal_mean = 0, normal_max = 0, vertex_rms = 0;
};

// Each rigid scene object of a report: the first explored object matched to it (a second one
// is an object too many, counted in `extra`).
std::vector<Outcome> Outcomes(const json& report, int* extra = nullptr) {
  std::vector<Outcome> out;
  std::set<std::string> seen;
  for (const json& o : report["objects"]) {
    if (!o.contains("truth")) continue;
    const json& t = o["truth"];
    const std::string c = t.value("category", "");
    if (c != "convex" && c != "concave") continue;
    if (!seen.insert(t.value("id", "")).second) {
      if (extra != nullptr) ++*extra;
      continue;
    }
    Outcome x;
    if (t.contains("errors") && !o["model"].is_null()) {
      const json& e = t["errors"];
      x.modelled = true;
      x.normal_mean = e.value("normal_deg_mean", 0.0);
      x.normal_max = e.value("normal_deg_max", 0.0);
      x.vertex_rms = e.value("vertex_mm_rms", 0.0);
      x.exact = o["features"]["surfaces"] == t["features"]["surfaces"] &&
                o["features"]["vertices"] == t["features"]["vertices"] &&
                o["features"]["parallel_pairs"] == t["features"]["parallel_pairs"];
    }
    out.push_back(x);
  }
  return out;
}

void Add(const std::vector<Outcome>& outcomes, SweepRow* row) {
  for (const Outcome& x : outcomes) {
    ++row->objects;
    if (!x.modelled) continue;
    // Running means over the modelled objects.
    ++row->modelled;
    row->exact += x.exact;
    row->normal_mean_deg += (x.normal_mean - row->normal_mean_deg) / row->modelled;
    row->vertex_mean_mm += (x.vertex_rms - row->vertex_mean_mm) / row->modelled;
    row->normal_worst_deg = std::max(row->normal_worst_deg, x.normal_max);
    row->vertex_worst_mm = std::max(row->vertex_worst_mm, x.vertex_rms);
  }
}

}  // namespace

json ScaledNoise(json scene, const json& profiles, double factor) {
  const auto scale = [&](json* section, const json& defaults, const std::string& key) {
    const double base =
        section->contains(key) ? (*section)[key].get<double>() : defaults.value(key, 0.0);
    (*section)[key] = base * factor;
  };
  json robot = scene.value("robot", json::object());
  scale(&robot, profiles["robot"], "repeatability_m");
  scene["robot"] = robot;
  json sensors = scene.value("sensors", json::object());
  for (const auto& [sensor, keys] : kScaled) {
    json s = sensors.value(sensor, json::object());
    for (const std::string& k : keys) scale(&s, profiles["sensors"][sensor], k);
    sensors[sensor] = s;
  }
  scene["sensors"] = sensors;
  return scene;
}

Result<Sweep> RunSweep(const SweepOptions& o) {
  std::error_code ec;
  std::filesystem::create_directories(o.work_dir, ec);
  if (!o.picture_dir.empty()) std::filesystem::create_directories(o.picture_dir, ec);
  const std::string profiles_path = o.paths.rules_dir() + "/sensor_profiles.json";
  std::ifstream in(profiles_path);
  const json profiles = json::parse(in, nullptr, false);
  if (!profiles.is_object()) return NotFound(profiles_path + ": cannot read the sensor profiles");
  Result<sim::ProfileKeys> keys = sim::LoadProfileKeys(profiles_path);
  if (!keys.ok()) return keys.status();

  // The scenes: the experiments' files and the generated sample.
  struct Base {
    std::string name, group;
    json scene;
  };
  std::vector<Base> bases;
  for (const std::string& name : o.experiments) {
    std::ifstream f(o.paths.scene(name));
    json scene = json::parse(f, nullptr, false);
    if (!scene.is_object()) return NotFound(o.paths.scene(name) + ": cannot read the scene");
    bases.push_back({name, "experiments", std::move(scene)});
  }
  for (int i = 0; i < o.generated; ++i) {
    sim::RandomSceneOptions r;
    r.seed = o.first_seed + static_cast<uint64_t>(i);
    r.kind = i % 2 == 0 ? sim::RandomKind::kConvex : sim::RandomKind::kConcave;
    r.objects = 1;
    Result<std::string> text = sim::RandomSceneJson(r, *keys);
    if (!text.ok()) return text.status();
    bases.push_back({"random-" + std::to_string(r.seed), "generated", json::parse(*text)});
  }

  Sweep sweep;
  std::vector<Pair> sheet;
  for (double level : o.levels) {
    SweepRow experiments{level, "experiments"}, generated{level, "generated"};
    for (const Base& b : bases) {
      for (int draw = 0; draw < o.draws; ++draw) {
        json scene = ScaledNoise(b.scene, profiles, level);
        scene["seed"] = b.scene.value("seed", 1) + 1000000 * draw;
        const std::string path = o.work_dir + "/sweep-scene.json";
        AEX_RETURN_IF_ERROR(WriteScene(scene, path));
        RunOptions r;
        r.scene_path = path;
        // The sheet: the generated shapes at the default noise, their models from the database.
        const bool pictured =
            !o.picture_dir.empty() && level == 1 && draw == 0 && b.group == "generated";
        if (pictured) r.db_path = o.work_dir + "/sweep.sqlite";
        Result<Run> run = RunScene(o.paths, r);
        if (!run.ok()) return run.status().WithContext(b.name + " at " + Num(level, 1) + "x");
        SweepRow* row = b.group == "experiments" ? &experiments : &generated;
        Add(Outcomes(run->report, &row->extra), row);
        if (!pictured) continue;
        Result<sim::Scene> parsed = sim::ParseScene(scene.dump(), path, *keys);
        if (!parsed.ok() || parsed->objects.empty()) continue;
        Result<sim::TruthObject> truth = sim::GroundTruth(parsed->objects[0]);
        if (!truth.ok()) continue;
        Pair p;
        p.left = truth->polyhedron;
        std::string outcome = "no model";
        const blackboard::Snapshot s = run->blackboard->snapshot();
        for (blackboard::EntityId e : s->EntitiesOfKind(blackboard::EntityKind::kObject)) {
          Result<geometry::Polyhedron> model = exploration::StoredModel(*s, e);
          if (!model.ok()) continue;
          p.right = std::move(*model);
          const std::vector<Outcome> x = Outcomes(run->report);
          outcome = x.empty() ? "no model" : x[0].exact ? "exact" : "not exact";
          break;
        }
        p.caption = b.name + ", " + std::to_string(truth->surfaces) + " faces: " + outcome;
        sheet.push_back(std::move(p));
      }
    }
    sweep.rows.push_back(experiments);
    sweep.rows.push_back(generated);
  }

  std::string& md = sweep.markdown;
  md += "\n## Noise sweep\n\nExperiments 1-3 and " + std::to_string(o.generated) +
        " generated objects (single-object scenes from seed " + std::to_string(o.first_seed) +
        ", convex and concave by turns, seeds no tuning looked at), each explored " +
        std::to_string(o.draws) +
        " times at each level with the noise drawn anew; a level scales every sensor's noise, its "
        "calibration errors and the arm's repeatability together (`rules/sensor_profiles.json`'s "
        "defaults at 1×). Errors are the truth's comparisons over the objects modelled; "
        "exact: surfaces, vertices and parallel pairs as the truth's.\n\n"
        "| level | objects | normal error mean (deg) | worst | vertex RMS mean (mm) | worst | "
        "exact | objects too many |\n|---|---|---|---|---|---|---|---|\n";
  for (const SweepRow& r : sweep.rows) {
    md += "| " + Num(r.level, 1) + "× | " + r.group + ", " + std::to_string(r.objects) + " | " +
          Num(r.normal_mean_deg, 2) + " | " + Num(r.normal_worst_deg, 2) + " | " +
          Num(r.vertex_mean_mm, 2) + " | " + Num(r.vertex_worst_mm, 2) + " | " +
          Num(r.objects > 0 ? 100.0 * r.exact / r.objects : 0, 0) + " % | " +
          std::to_string(r.extra) + " |\n";
  }
  if (o.picture_dir.empty()) return sweep;

  // The plot: errors and the share exact against the level, one curve a group.
  std::string data[2];
  for (const SweepRow& r : sweep.rows) {
    char line[160];
    std::snprintf(line, sizeof line, "%g %.4f %.4f %.4f %.4f %.2f\n", r.level, r.normal_mean_deg,
                  r.normal_worst_deg, r.vertex_mean_mm, r.vertex_worst_mm,
                  r.objects > 0 ? 100.0 * r.exact / r.objects : 0);
    data[r.group == "experiments" ? 0 : 1] += line;
  }
  const std::string plot_path = o.picture_dir + "/noise-sweep.png";
  std::string script = "set terminal pngcairo size 1200,380 font 'sans,10'\nset output '" +
                       plot_path +
                       "'\nset multiplot layout 1,3\nset logscale x 2\nset xrange [0.4:5]\n"
                       "set xlabel 'noise level (x the default)'\nset key top left\n"
                       "$experiments << EOD\n" +
                       data[0] + "EOD\n$generated << EOD\n" + data[1] + "EOD\n";
  script +=
      "set title 'normal error'\nset ylabel 'deg'\nplot $experiments using 1:2 with linespoints "
      "title 'experiments 1-3, mean', $experiments using 1:3 with linespoints title 'worst', "
      "$generated using 1:2 with linespoints title 'generated, mean', $generated using 1:3 with "
      "linespoints title 'worst'\n";
  script +=
      "set title 'vertex error (RMS per object)'\nset ylabel 'mm'\nplot $experiments using 1:4 "
      "with linespoints title 'experiments 1-3, mean', $experiments using 1:5 with linespoints "
      "title 'worst', $generated using 1:4 with linespoints title 'generated, mean', $generated "
      "using 1:5 with linespoints title 'worst'\n";
  script +=
      "set title 'objects exact'\nset ylabel '%'\nset yrange [0:105]\nset key bottom left\n"
      "plot $experiments using "
      "1:6 with linespoints title 'experiments 1-3', $generated using 1:6 with linespoints title "
      "'generated'\nunset multiplot\n";
  AEX_RETURN_IF_ERROR(Gnuplot(script));
  md += "\n![the noise sweep](" + o.picture_link + "/noise-sweep.png)\n";
  if (!sheet.empty()) {
    AEX_RETURN_IF_ERROR(WriteSheet(sheet, o.picture_dir + "/generated-sheet.png"));
    md +=
        "\n### The generated shapes and their models\n\nEach generated object of the sample at "
        "the default noise: the truth on the left, our model on the right (both framed on the "
        "truth).\n\n![generated shapes and their models](" +
        o.picture_link + "/generated-sheet.png)\n";
  }
  return sweep;
}

}  // namespace aex::evidence
