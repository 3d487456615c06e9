#include "evidence/experiments.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "daemon/explore.h"
#include "evidence/format.h"
#include "evidence/pictures.h"
#include "geometry/angles.h"
#include "knowledge_sources/range/surface_normal.h"

namespace aex::evidence {

namespace {

using geometry::Vec3;
using nlohmann::json;

// A list of angles, or a dash for none.
std::string Angles(const json& a) {
  if (!a.is_array() || a.empty()) return "—";
  std::string out;
  for (const json& x : a) out += (out.empty() ? "" : ", ") + Num(x.get<double>(), 1);
  return out;
}

std::string Count(const json& features, const char* key) {
  return features.is_object() && features.contains(key) && features[key].is_number()
             ? std::to_string(features[key].get<int>())
             : "—";
}

int SensingActions(const json& report) {
  int n = 0;
  for (const auto& [sensor, count] : report["actions"]["by_sensor"].items()) n += count.get<int>();
  return n;
}

std::string BySensor(const json& report) {
  std::string out;
  for (const auto& [sensor, count] : report["actions"]["by_sensor"].items())
    out += (out.empty() ? "" : ", ") + sensor + " " + std::to_string(count.get<int>());
  return out;
}

// The report's object matched to scene object `id`, or null.
const json* Object(const json& report, const std::string& id) {
  for (const json& o : report["objects"]) {
    if (o.contains("truth") && o["truth"].value("id", "") == id) return &o;
  }
  return nullptr;
}

// Which mechanisms measured the object's surfaces first (what found the faces the reference's
// arm could not reach, for one), from the blackboard.
std::string FoundBy(const blackboard::State& s, const json& o) {
  std::map<std::string, int> by;
  for (blackboard::EntityId e : s.EntitiesOfKind(blackboard::EntityKind::kObject)) {
    if (s.entity(e)->label != o.value("id", "")) continue;
    for (blackboard::EntityId surface : s.Children(e, blackboard::EntityKind::kSurface)) {
      const blackboard::Descriptor* plane = s.Current(surface, "surface.plane");
      const std::vector<const blackboard::Descriptor*> history =
          s.History(surface, "surface.plane");
      if (plane == nullptr || history.empty()) continue;
      ++by[history.front()->provenance.knowledge_source];
    }
  }
  if (by.empty()) return "";
  std::string out = "\nSurfaces first measured by: ";
  bool first = true;
  for (const auto& [ks, n] : by) {
    out += (first ? "" : ", ") + ks + " " + std::to_string(n);
    first = false;
  }
  return out + " (surfaces on the blackboard; the model merges those of one plane).\n";
}

bool Rigid(const json& o) {
  const std::string c = o["truth"].value("category", "");
  return c == "convex" || c == "concave";
}

// Surfaces, vertices and parallel pairs as the truth's (a rigid object), the imprint within 5 %
// (a thin one), the category right (a compliant one).
bool Exact(const json& o) {
  const json& t = o["truth"];
  if (o["category"] != t["category"]) return false;
  if (t["category"] == "thin") return t["errors"].value("imprint_area_rel", 1.0) <= 0.05;
  if (!Rigid(o)) return true;
  for (const char* k : {"surfaces", "vertices", "parallel_pairs"}) {
    if (o["features"][k] != t["features"][k]) return false;
  }
  return true;
}

class Builder {
 public:
  explicit Builder(const ExperimentsOptions& o) : o_(o) {}

  Status Build();
  Experiments Take() { return {std::move(md_), std::move(checks_)}; }

 private:
  // --- running --------------------------------------------------------------------------------
  Result<Run> Explore(const std::string& scene, const std::string& order = "",
                      const std::string& tag = "") {
    RunOptions r;
    r.scene_path = o_.paths.scene(scene);
    if (!order.empty()) r.order_path = o_.paths.source_dir + "/scenes/orders/" + order + ".json";
    r.db_path = o_.work_dir + "/" + scene + tag + ".sqlite";
    return RunScene(o_.paths, r);
  }
  bool Pictures() const { return !o_.picture_dir.empty(); }
  std::string PicturePath(const std::string& name) const { return o_.picture_dir + "/" + name; }
  void Picture(const std::string& name, const std::string& alt) {
    md_ += "![" + alt + "](" + o_.picture_link + "/" + name + ")\n";
  }

  // --- checks ---------------------------------------------------------------------------------
  void Expect(const std::string& scene, const std::string& subject, const std::string& what,
              double value, const std::string& relation, double aim) {
    checks_.push_back({scene, subject, what, value, relation, aim});
    scene_checks_.push_back(checks_.back());
  }
  void ObjectChecks(const std::string& scene, const json& o);
  void ChecksList() {
    if (scene_checks_.empty()) return;
    md_ += "\nChecks (asserted by `tests/evidence/`):\n\n";
    for (const Check& c : scene_checks_) md_ += "- " + c.Text() + "\n";
    scene_checks_.clear();
  }

  // --- sections -------------------------------------------------------------------------------
  Status Experiment(int n, const std::string& title);
  void ObjectSection(const std::string& scene, const json& o);
  Status Flexibility();
  Status Degradation();
  Status FixedSequence();
  Status Alignment();
  Status Calibration();

  const ExperimentsOptions& o_;
  json reference_;
  std::map<int, json> reports_;  // scene n's auto run
  std::string md_;
  std::vector<Check> checks_, scene_checks_;
};

void Builder::ObjectChecks(const std::string& scene, const json& o) {
  const json& t = o["truth"];
  const std::string id = t.value("id", "");
  const std::string truth_category = t.value("category", "");
  Expect(scene, id, "category " + o.value("category", "") + ", the truth's " + truth_category,
         o["category"] == t["category"] ? 1 : 0, "==", 1);
  checks_.back().yes_no = scene_checks_.back().yes_no = true;
  const json& e = t.value("errors", json::object());
  if (truth_category == "thin") {
    Expect(scene, id, "imprint area error (%)", 100 * e.value("imprint_area_rel", 1.0), "<=", 5);
    return;
  }
  if (truth_category == "compliant") {
    const double truth_k = t.value("stiffness_n_per_m", 0.0);
    const double k = o["stiffness_n_per_m"].is_number() ? o["stiffness_n_per_m"].get<double>() : 0;
    Expect(scene, id, "stiffness error (%)", 100 * std::abs(k - truth_k) / truth_k, "<=", 10);
    return;
  }
  if (o["model"].is_null()) {
    Expect(scene, id, "a model", 0, "==", 1);
    return;
  }
  for (const char* k : {"surfaces", "vertices", "parallel_pairs"}) {
    Expect(scene, id, std::string(k) == "parallel_pairs" ? "parallel pairs" : k,
           o["features"][k].get<int>(), "==", t["features"][k].get<int>());
  }
  Expect(scene, id, "normal error mean (deg)", e.value("normal_deg_mean", 180.0), "<=", 1);
  Expect(scene, id, "vertex error RMS (mm)", e.value("vertex_mm_rms", 1e3), "<=", 2);
  Expect(scene, id, "volume IoU", e.value("volume_iou", 0.0), ">=", 0.9);
  if (e.contains("haptic_angle_deg_max"))
    Expect(scene, id, "haptic edge angles, worst error (deg)", e["haptic_angle_deg_max"], "<=", 3);
}

void Builder::ObjectSection(const std::string& scene, const json& o) {
  const json& t = o["truth"];
  const std::string id = t.value("id", "");
  md_ += "\n### " + id + " (" + o.value("id", "") + "): " + o.value("category", "") +
         ", the truth " + t.value("category", "") + "\n\n";
  const json* ref = nullptr;
  if (reference_["objects"].contains(scene) && reference_["objects"][scene].contains(id))
    ref = &reference_["objects"][scene][id];
  const json& f = o["features"];
  const json& tf = t["features"];
  if (Rigid(o)) {
    if (ref != nullptr) {
      md_ += "| Table " + (*ref)["table"].get<std::string>() +
             " | the reference | its object | ours | our scene's truth |\n|---|---|---|---|---|\n";
    } else {
      md_ += "| | ours | the truth |\n|---|---|---|\n";
    }
    const auto row = [&](const std::string& label, const std::string& ours,
                         const std::string& truth, const char* key) {
      md_ += "| " + label + " | ";
      if (ref != nullptr) {
        md_ += (key ? Count((*ref)["found"], key)
                    : Angles((*ref)["found"]["haptic_edge_angles_deg"])) +
               " | " +
               (key ? Count((*ref)["actual"], key)
                    : Angles((*ref)["actual"]["haptic_edge_angles_deg"])) +
               " | ";
      }
      md_ += ours + " | " + truth + " |\n";
    };
    row("surfaces", Count(f, "surfaces"), Count(tf, "surfaces"), "surfaces");
    row("vertices", Count(f, "vertices"), Count(tf, "vertices"), "vertices");
    row("pairs of parallel surfaces", Count(f, "parallel_pairs"), Count(tf, "parallel_pairs"),
        "parallel_pairs");
    row("edges located by touch", Count(f, "haptic_edges"),
        std::to_string(tf.value("haptic_edge_angles_deg", json::array()).size()), "haptic_edges");
    row("angles between them (deg)", Angles(f["haptic_edge_angles_deg"]),
        Angles(tf.value("haptic_edge_angles_deg", json::array())), nullptr);
    if (ref != nullptr && ref->contains("note"))
      md_ += "\nThe reference: " + (*ref)["note"].get<std::string>() + ".\n";
    const json& e = t.value("errors", json::object());
    if (!o["model"].is_null()) {
      md_ += "\nOurs against the truth: normal error mean " +
             Num(e.value("normal_deg_mean", 0.0), 2) + "° (worst " +
             Num(e.value("normal_deg_max", 0.0), 2) + "°), vertex error RMS " +
             Num(e.value("vertex_mm_rms", 0.0), 2) + " mm, volume IoU " +
             Num(e.value("volume_iou", 0.0), 3);
      if (e.contains("haptic_angle_deg_max")) {
        md_ += ", haptic edge angles within " + Num(e["haptic_angle_deg_max"], 1) +
               "° of the truth's and their corners within " +
               Num(e.value("haptic_corner_mm_max", 0.0), 1) + " mm";
      }
      md_ += ".";
      const json unsensed = o.value("unsensed", json::array());
      md_ += unsensed.empty() ? " Every face was sensed.\n"
                              : " Faces no sensor measured: " + std::to_string(unsensed.size()) +
                                    " (" + unsensed[0].value("reason", "") +
                                    (unsensed.size() > 1 ? ", ..." : "") + ").\n";
    }
  } else if (t.value("category", "") == "thin" && o["imprint"].is_object()) {
    const json& im = o["imprint"];
    md_ += "Composite tactile imprint: area " + Num(1e6 * im.value("area_m2", 0.0), 0) +
           " mm² for the truth's " + Num(1e6 * t.value("footprint_m2", 0.0), 0) + " (" +
           Num(100 * t["errors"].value("imprint_area_rel", 0.0), 1) + " % off), length " +
           Num(1e3 * im.value("length_m", 0.0), 1) + " mm, width " +
           Num(1e3 * im.value("width_m", 0.0), 1) + " mm, " +
           std::to_string(im.value("presses", 0)) + " presses, outline of " +
           std::to_string(im.value("outline", json::array()).size()) + " corners.\n";
  } else if (t.value("category", "") == "compliant") {
    const json& k = o["stiffness_n_per_m"];
    md_ += k.is_number() ? "Stiffness " + Num(k.get<double>(), 0) + " N/m for the truth's " +
                               Num(t.value("stiffness_n_per_m", 0.0), 0) + " N/m"
                         : std::string("No stiffness measured");
    md_ += "; modelled from the laser alone (surfaces " + Count(f, "surfaces") + " of " +
           Count(tf, "surfaces") + ", normal error mean " +
           Num(t.value("errors", json::object()).value("normal_deg_mean", 0.0), 2) +
           "°, volume IoU " + Num(t.value("errors", json::object()).value("volume_iou", 0.0), 3) +
           ").\n";
  } else {
    md_ += "No model (category " + o.value("category", "") + ").\n";
  }
}

Status Builder::Experiment(int n, const std::string& title) {
  const std::string scene = "experiment-" + std::to_string(n);
  Result<Run> run = Explore(scene);
  if (!run.ok()) return run.status();
  const json& r = run->report;
  reports_[n] = r;
  std::ifstream in(o_.paths.scene(scene));
  const json scene_json = json::parse(in, nullptr, false);
  md_ += "\n## Experiment " + std::to_string(n) + ": " + title + "\n\n" +
         (scene_json.is_object() ? scene_json.value("description", "") : "") + "\n\n";
  if (Pictures() && run->blackboard != nullptr) {
    const blackboard::Snapshot s = run->blackboard->snapshot();
    const blackboard::Store& store = run->blackboard->store();
    if (WriteObservationImage(*s, store, "image", PicturePath(scene + "-camera.png")).ok() &&
        WriteObservationImage(*s, store, "thresholded_image", PicturePath(scene + "-threshold.png"))
            .ok()) {
      Picture(scene + "-camera.png", "the camera's image");
      Picture(scene + "-threshold.png", "the image thresholded");
      md_ +=
          "\nThe camera's image and the image thresholded (dynamic thresholding, section 4.1).\n\n";
    }
    if (WriteScansPlot(*s, store, PicturePath(scene + "-scans.png")).ok()) {
      Picture(scene + "-scans.png", "the coarse scans");
      md_ +=
          "\nThe laser's coarse scans of the first object (section 4.2.1), a curve per scan "
          "line.\n\n";
    }
    if (n == 1 || n == 2 || n == 3 || n == 6) {
      const geometry::Box3 workspace(Vec3(0, 0, 0), Vec3(0.305, 0.305, 0.06));
      Result<std::vector<std::string>> steps =
          WriteStepsPicture(*s, workspace, PicturePath(scene + "-steps.png"));
      if (!steps.ok()) return steps.status();
      Picture(scene + "-steps.png", "the models after each step");
      md_ +=
          "\nThe cell's models after each step that changed one (boxes where no model is yet, as "
          "the reference's Figures 5.8-5.14 show).\n";
    }
    for (const json& o : r["objects"]) {
      if (!o["imprint"].is_object() || !o["imprint"].contains("image_png_base64")) continue;
      const std::string name = scene + "-imprint-" + o["truth"].value("id", "") + ".png";
      if (WriteImprint(o["imprint"]["image_png_base64"], PicturePath(name)).ok()) {
        Picture(name, "the composite imprint of " + o["truth"].value("id", ""));
        md_ += "\nThe composite tactile imprint of the " + o["truth"].value("id", "") + ".\n";
      }
    }
  }
  for (const json& o : r["objects"]) {
    if (!o.contains("truth")) continue;
    ObjectSection(scene, o);
    if (run->blackboard != nullptr && Rigid(o)) md_ += FoundBy(*run->blackboard->snapshot(), o);
    ObjectChecks(scene, o);
  }
  md_ += "\n" + std::to_string(SensingActions(r)) + " sensing actions (" + BySensor(r) +
         "), robot time " + Num(r["time"]["robot_s"], 0) +
         " s, stop: " + r.value("stop_reason", "") + ".\n";
  for (const json& missed : r.value("missed_truth_objects", json::array()))
    md_ += "Not found: " + missed.get<std::string>() + ".\n";
  ChecksList();
  return Status::Ok();
}

Status Builder::Flexibility() {
  md_ +=
      "\n## Experiment 7: flexibility, two orderings of the same work\n\n"
      "The cell of experiment 6 explored in the two fixed orderings of the reference's "
      "Figures 5.55-5.57 (`scenes/orders/`), as an operator who changes the order of work "
      "would.\n\n| object | task by task | object by object | the truth |\n|---|---|---|---|\n";
  Result<Run> by_task = Explore("experiment-7", "experiment-7-by-task", "-by-task");
  if (!by_task.ok()) return by_task.status();
  Result<Run> by_object = Explore("experiment-7", "experiment-7-by-object", "-by-object");
  if (!by_object.ok()) return by_object.status();
  // The category and the solid's counts, or a thin object's imprint.
  const auto features = [](const json* o) {
    if (o == nullptr) return std::string("not found");
    const json& f = (*o)["features"];
    if ((*o)["imprint"].is_object())
      return (*o)["category"].get<std::string>() + ", imprint " +
             Num(1e6 * (*o)["imprint"].value("area_m2", 0.0), 0) + " mm²";
    return (*o)["category"].get<std::string>() + ", " + Count(f, "surfaces") + " / " +
           Count(f, "vertices") + " / " + Count(f, "parallel_pairs");
  };
  int differ = 0, exact = 0;
  for (const json& o : by_task->report["objects"]) {
    const std::string id = o["truth"].value("id", "");
    const json* other = Object(by_object->report, id);
    const std::string a = features(&o), b = features(other);
    // What must not change: the category and a solid's counts; an imprint's area is measured
    // anew (each within 5 % of the truth's counts as the same).
    const auto same = [&](const json* x) {
      return x == nullptr ? std::string()
             : (*x)["imprint"].is_object()
                 ? (*x)["category"].get<std::string>() + (Exact(*x) ? " exact" : "")
                 : features(x);
    };
    differ += same(&o) != same(other);
    exact += Exact(o) && other != nullptr && Exact(*other);
    const json& t = o["truth"];
    const json& tf = t["features"];
    md_ += "| " + id + " | " + a + " | " + b + " | " + t.value("category", "") + ", " +
           (t.contains("footprint_m2")
                ? "footprint " + Num(1e6 * t["footprint_m2"].get<double>(), 0) + " mm²"
                : Count(tf, "surfaces") + " / " + Count(tf, "vertices") + " / " +
                      Count(tf, "parallel_pairs")) +
           " |\n";
  }
  md_ += "\n(category, surfaces / vertices / parallel pairs.) Task by task: " +
         std::to_string(SensingActions(by_task->report)) + " sensing actions, robot time " +
         Num(by_task->report["time"]["robot_s"], 0) +
         " s; object by object: " + std::to_string(SensingActions(by_object->report)) + ", " +
         Num(by_object->report["time"]["robot_s"], 0) +
         " s. The reference: \"the final "
         "outcome has not changed in any sense due to the change in the ordering\".\n";
  Expect("experiment-7", "", "objects whose features differ between the orderings", differ,
         "==", 0);
  Expect("experiment-7", "", "objects exact in both orderings", exact,
         "==", static_cast<double>(by_task->report["objects"].size()));
  ChecksList();
  return Status::Ok();
}

Status Builder::Degradation() {
  const json& six = reports_.at(6);
  const json& eight = reports_.at(8);
  md_ += "\n### What degraded (experiment 8 against experiment 6, the same cell)\n\n";
  const json degraded = eight.value("degraded", json::object());
  for (const auto& [sensor, why] : degraded.items())
    md_ += "- " + sensor + ": " + why.get<std::string>() + "\n";
  md_ +=
      "\n| object | surfaces / vertices, 6 | 8 | normal error mean, 6 | 8 | IoU, 6 | 8 |\n"
      "|---|---|---|---|---|---|---|\n";
  for (const json& o : six["objects"]) {
    const std::string id = o["truth"].value("id", "");
    const json* d = Object(eight, id);
    const auto sv = [](const json* x) {
      if (x == nullptr) return std::string("not found");
      if ((*x)["imprint"].is_object()) return std::string("imprint");
      return Count((*x)["features"], "surfaces") + " / " + Count((*x)["features"], "vertices");
    };
    const auto err = [](const json* x, const char* key, int digits) {
      if (x == nullptr || !(*x)["truth"].contains("errors") ||
          !(*x)["truth"]["errors"].contains(key))
        return std::string("—");
      return Num((*x)["truth"]["errors"][key].get<double>(), digits);
    };
    md_ += "| " + id + " | " + sv(&o) + " | " + sv(d) + " | " + err(&o, "normal_deg_mean", 2) +
           " | " + err(d, "normal_deg_mean", 2) + " | " + err(&o, "volume_iou", 3) + " | " +
           err(d, "volume_iou", 3) + " |\n";
  }
  const double t6 = six["time"]["robot_s"], t8 = eight["time"]["robot_s"];
  md_ += "\nRobot time " + Num(t8, 0) + " s against " + Num(t6, 0) + " s (" + Num(t8 / t6, 2) +
         "×: the laser's scan of the whole workspace stands in for the camera), " +
         std::to_string(SensingActions(eight)) + " sensing actions against " +
         std::to_string(SensingActions(six)) +
         ". Objects found: " + std::to_string(eight["objects"].size()) +
         " of 4; the reference found 3 of 4 (its " + "thresholded scan lost the thin key).\n";
  Expect("experiment-8", "", "scene objects not found",
         static_cast<double>(eight.value("missed_truth_objects", json::array()).size()), "==", 0);
  ChecksList();
  return Status::Ok();
}

Status Builder::FixedSequence() {
  md_ +=
      "\n## Auto mode against the reference's fixed sequence\n\n"
      "Each scene again in the reference's fixed sequence (`scenes/orders/reference.json`: "
      "every task on every target in the order of section 5.3), beside the scheduler's "
      "choices (auto).\n\n| scene | sensing actions, auto | fixed | robot time (s), auto | "
      "fixed | objects exact, auto | fixed |\n|---|---|---|---|---|---|---|\n";
  int auto_total = 0, fixed_total = 0, auto_exact = 0, fixed_exact = 0;
  double auto_s = 0, fixed_s = 0;
  for (int n = 1; n <= 8; ++n) {
    const std::string scene = "experiment-" + std::to_string(n);
    Result<Run> fixed = Explore(scene, "reference", "-fixed");
    if (!fixed.ok()) return fixed.status();
    const json& a = reports_.at(n);
    const json& f = fixed->report;
    const auto exact = [](const json& r) {
      int e = 0;
      for (const json& o : r["objects"]) e += o.contains("truth") && Exact(o);
      return e;
    };
    auto_total += SensingActions(a), fixed_total += SensingActions(f);
    auto_s += a["time"]["robot_s"].get<double>(), fixed_s += f["time"]["robot_s"].get<double>();
    auto_exact += exact(a), fixed_exact += exact(f);
    md_ += "| " + scene + " | " + std::to_string(SensingActions(a)) + " | " +
           std::to_string(SensingActions(f)) + " | " + Num(a["time"]["robot_s"], 0) + " | " +
           Num(f["time"]["robot_s"], 0) + " | " + std::to_string(exact(a)) + " of " +
           std::to_string(a["objects"].size()) + " | " + std::to_string(exact(f)) + " of " +
           std::to_string(f["objects"].size()) + " |\n";
  }
  md_ += "| all | " + std::to_string(auto_total) + " | " + std::to_string(fixed_total) + " | " +
         Num(auto_s, 0) + " | " + Num(fixed_s, 0) + " | " + std::to_string(auto_exact) + " | " +
         std::to_string(fixed_exact) +
         " |\n\n(Exact: surfaces, vertices and parallel pairs as "
         "the truth's for a rigid object, the imprint's area within 5 % for a thin one, the "
         "category right for a compliant one.)\n";
  Expect("fixed-sequence", "", "sensing actions, auto over the fixed sequence", auto_total,
         "<=", fixed_total);
  Expect("fixed-sequence", "", "objects exact, auto (of the fixed sequence's)", auto_exact,
         ">=", fixed_exact);
  ChecksList();
  return Status::Ok();
}

// Table 4.1: ten faces turned as the reference's object was, each the sloped top of a block; the
// laser's three-point normal (range.surface_normal) gives d and e.
Status Builder::Alignment() {
  const json& rows = reference_["table_4_1"]["rows"];
  json scene = {{"format", "aex-scene/1"},
                {"name", "alignment"},
                {"description",
                 "Table 4.1's fixture: ten blocks whose tops are turned as the reference's "
                 "object was for its ten measurements (d and e of eqs. 4.4-4.6)"},
                {"workspace", {{"min", {0, 0, 0}}, {"max", {0.305, 0.305, 0.2}}}},
                {"objects", json::array()}};
  std::vector<Vec3> normals, positions;
  for (size_t i = 0; i < rows.size(); ++i) {
    // d = 90 + the normal's elevation; e its azimuth (-90: along +y, eq. 4.6).
    const double elevation = geometry::Radians(rows[i]["d"].get<double>() - 90);
    const double e = rows[i]["e"].get<double>();
    const double azimuth = geometry::Radians(e == -90 ? 90 : e);
    const Vec3 n(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                 std::sin(elevation));
    const Vec3 at(0.045 + 0.07 * static_cast<double>(i % 4),
                  0.05 + 0.09 * static_cast<double>(i / 4), 0);
    json vertices = json::array();
    for (double x : {-0.018, 0.018}) {
      for (double y : {-0.018, 0.018}) {
        vertices.push_back({x, y, 0});
        vertices.push_back({x, y, 0.035 - (n.x() * x + n.y() * y) / n.z()});
      }
    }
    scene["objects"].push_back(
        {{"id", "face-" + std::to_string(i + 1)},
         {"shape", {{"type", "convex"}, {"vertices", vertices}}},
         {"pose", {{"position", {at.x(), at.y(), 0}}, {"rpy_deg", {0, 0, 0}}}}});
    normals.push_back(n);
    positions.push_back(at);
  }
  const std::string path = o_.work_dir + "/alignment.json";
  AEX_RETURN_IF_ERROR(WriteScene(scene, path));
  const std::string order = o_.work_dir + "/alignment-order.json";
  json steps = json::array();
  steps.push_back({{"knowledge_source", "vision.localize_objects"}, {"targets", "first"}});
  for (const char* ks : {"range.centroid_height", "range.surface_count", "range.surface_normal"})
    steps.push_back({{"knowledge_source", ks}, {"targets", "each"}});
  std::ofstream(order) << json{{"format", "aex-order/1"}, {"steps", steps}}.dump(1);
  RunOptions r;
  r.scene_path = path;
  r.order_path = order;
  r.db_path = o_.work_dir + "/alignment.sqlite";
  Result<Run> run = RunScene(o_.paths, r);
  if (!run.ok()) return run.status();
  // Each face's measurement: of the normals the laser took on the block, the one nearest the
  // top's.
  const blackboard::Snapshot s = run->blackboard->snapshot();
  std::vector<std::optional<Vec3>> measured(rows.size());
  for (size_t a = 1; a <= s->action_count(); ++a) {
    const blackboard::Action* action = s->action(static_cast<blackboard::ActionId>(a));
    if (action->knowledge_source != "range.surface_normal") continue;
    const blackboard::Descriptor* plane = s->Current(action->target, "surface.plane");
    const blackboard::Entity* object =
        s->AncestorOfKind(action->target, blackboard::EntityKind::kObject);
    if (plane == nullptr || object == nullptr) continue;
    const blackboard::Descriptor* p = s->Current(object->id, "object.position");
    if (p == nullptr) continue;
    size_t k = 0;
    for (size_t i = 1; i < positions.size(); ++i) {
      if ((positions[i] - std::get<Vec3>(p->value)).head<2>().norm() <
          (positions[k] - std::get<Vec3>(p->value)).head<2>().norm())
        k = i;
    }
    const Vec3 n = std::get<geometry::Plane>(plane->value).normal();
    if (!measured[k] || n.dot(normals[k]) > measured[k]->dot(normals[k])) measured[k] = n;
  }
  md_ += "\n## Table 4.1: the laser's alignment angles\n\n" +
         reference_["table_4_1"]["about"].get<std::string>() +
         ". Ours: ten blocks whose tops are turned to the reference's measured d and e, each "
         "top's normal from the laser's three points (`range.surface_normal`).\n\n"
         "| the reference: measured d | e | computed d | e | ours: true d | e | computed d | e | "
         "error d | e |\n|---|---|---|---|---|---|---|---|---|---|\n";
  double worst_ref = 0, worst = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const json& row = rows[i];
    worst_ref =
        std::max({worst_ref, std::abs(row["d"].get<double>() - row["d_computed"].get<double>()),
                  std::abs(row["e"].get<double>() - row["e_computed"].get<double>())});
    const knowledge_sources::range::AlignmentAngles truth =
        knowledge_sources::range::Alignment(normals[i]);
    md_ += "| " + Num(row["d"], 1) + " | " + Num(row["e"], 1) + " | " + Num(row["d_computed"], 2) +
           " | " + Num(row["e_computed"], 2) + " | " + Num(truth.d_deg, 2) + " | " +
           Num(truth.e_deg, 2) + " | ";
    if (!measured[i]) {
      md_ += "not measured | | | |\n";
      worst = 180;
      continue;
    }
    const knowledge_sources::range::AlignmentAngles ours =
        knowledge_sources::range::Alignment(*measured[i]);
    // e is an azimuth folded into (-90, 90]: -90 and 89.9 are 0.1 apart.
    double de = std::fmod(std::abs(ours.e_deg - truth.e_deg), 180.0);
    de = std::min(de, 180 - de);
    const double dd = std::abs(ours.d_deg - truth.d_deg);
    worst = std::max({worst, dd, de});
    md_ += Num(ours.d_deg, 2) + " | " + Num(ours.e_deg, 2) + " | " + Num(dd, 2) + " | " +
           Num(de, 2) + " |\n";
  }
  md_ += "\nThe reference's computed angles were up to " + Num(worst_ref, 2) +
         "° off its measured ones (its measurement of the angles included); ours are up to " +
         Num(worst, 2) + "° off the truth.\n";
  Expect("table-4.1", "", "alignment angles, worst error (deg)", worst, "<=", 1);
  ChecksList();
  return Status::Ok();
}

// Table 4.3: the wrist's calibration fixture (aexd calibrate force).
Status Builder::Calibration() {
  daemon::ExploreOptions e;
  e.scene_path = o_.paths.scene("calibration-force");
  e.rules_dir = o_.paths.rules_dir();
  e.plugin_dir = o_.paths.plugin_dir;
  Result<daemon::ExploreResult> r = daemon::CalibrateForce(e);
  if (!r.ok()) return r.status();
  const json report = json::parse(r->report_json);
  const json& c = report["force_calibration"];
  md_ += "\n## Table 4.3: normals from the wrist's force and from four touched points\n\n" +
         reference_["table_4_3"]["about"].get<std::string>() +
         ". Ours: `aexd calibrate force` on its fixture of four frustums (`scenes/calibration-"
         "force.json`), ten test faces sloped 30-55°; theta is the normal's azimuth, phi its "
         "angle from the vertical.\n\n| the reference: force theta | phi | points theta | phi | "
         "measured theta | phi | ours: force theta | phi | points theta | phi | truth theta | "
         "phi |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  const json& ref = reference_["table_4_3"]["rows"];
  double ref_force = 0, ref_points = 0, force = 0, points = 0;
  const json& test = c.value("test", json::array());
  for (size_t i = 0; i < std::max(ref.size(), test.size()); ++i) {
    md_ += "| ";
    if (i < ref.size()) {
      const json& x = ref[i];
      for (const char* k : {"theta_f", "phi_f", "theta_p", "phi_p", "theta_m", "phi_m"})
        md_ += std::to_string(x[k].get<int>()) + " | ";
      // The angle between two directions given as (theta, phi).
      const auto dir = [](double theta, double phi) {
        const double t = geometry::Radians(theta), p = geometry::Radians(phi);
        return Vec3(std::sin(p) * std::cos(t), std::sin(p) * std::sin(t), std::cos(p));
      };
      const Vec3 m = dir(x["theta_m"], x["phi_m"]);
      ref_force = std::max(ref_force, geometry::Degrees(std::acos(std::clamp(
                                          dir(x["theta_f"], x["phi_f"]).dot(m), -1.0, 1.0))));
      ref_points = std::max(ref_points, geometry::Degrees(std::acos(std::clamp(
                                            dir(x["theta_p"], x["phi_p"]).dot(m), -1.0, 1.0))));
    } else {
      md_ += "| | | | | | ";
    }
    if (i < test.size()) {
      const json& row = test[i];
      const json truth = row.value("truth", json::object());
      md_ += Num(row["force"]["theta_deg"], 1) + " | " + Num(row["force"]["phi_deg"], 1) + " | " +
             Num(row["position"]["theta_deg"], 1) + " | " + Num(row["position"]["phi_deg"], 1) +
             " | " + Num(truth.value("theta_deg", NAN), 1) + " | " +
             Num(truth.value("phi_deg", NAN), 1) + " |\n";
      force = std::max(force, row.value("force_error_deg", 180.0));
      points = std::max(points, row.value("position_error_deg", 180.0));
    } else {
      md_ += " | | | | | |\n";
    }
  }
  md_ += "\nThe reference's normals from the force were up to " + Num(ref_force, 1) +
         "° from its measured ones, from the points up to " + Num(ref_points, 1) +
         "°; ours (the force corrected by the fitted scale factors " + Num(c["scale"][0], 3) +
         ", " + Num(c["scale"][1], 3) + ", 1 and friction " + Num(c.value("friction_mu", 0.0), 3) +
         ") up to " + Num(force, 2) + "° and " + Num(points, 2) + "° from the truth.\n";
  Expect("table-4.3", "", "normal from the corrected force, worst error (deg)", force, "<=", 1);
  Expect("table-4.3", "", "normal from four touched points, worst error (deg)", points, "<=", 1);
  ChecksList();
  return Status::Ok();
}

Status Builder::Build() {
  std::error_code ec;
  std::filesystem::create_directories(o_.work_dir, ec);
  if (Pictures()) std::filesystem::create_directories(o_.picture_dir, ec);
  const std::string reference_path = o_.paths.source_dir + "/evidence/reference.json";
  std::ifstream in(reference_path);
  reference_ = json::parse(in, nullptr, false);
  if (!reference_.is_object())
    return NotFound(reference_path + ": cannot read the reference's figures");

  md_ +=
      "# The experiments\n\nThe reference's experiments (its chapter 5 and Tables 4.1 and "
      "4.3) explored by aex as it is, on the simulated workcell with the default sensor "
      "profile: for each object the reference's table, ours and the truth's side by side, "
      "our errors against the truth, and what each exploration cost. Made by "
      "`scripts/evidence.sh` (" +
      o_.stamp +
      "); do not edit it by hand. The checks under "
      "each experiment are what `tests/evidence/` asserts.\n\n"
      "The scenes are ours (`scenes/`), built from the reference's figures and text: where "
      "its object is not given exactly (experiment 1's block, for one), our truth is not its "
      "object, and the two truth columns differ.\n";
  const std::vector<std::pair<int, std::string>> experiments = {
      {1, "a simple polyhedral object (section 5.3.1, Table 5.1)"},
      {2, "haptic exploration of two sloped faces (section 5.3.2, Table 5.2)"},
      {3, "a concave object (section 5.3.3, Table 5.3)"},
      {4, "thin planar objects: composite tactile imprints (section 5.3.4)"},
      {5, "compliant objects (section 5.3.5)"},
      {6, "a cell of several objects (section 5.3.6, Tables 5.4 and 5.5)"},
      {8, "graceful degradation: no camera, no wrist (section 5.5)"}};
  for (const auto& [n, title] : experiments) {
    if (n == 8) AEX_RETURN_IF_ERROR(Flexibility());
    AEX_RETURN_IF_ERROR(Experiment(n, title));
  }
  // Experiment 7 in auto mode is experiment 6's cell again: the fixed sequence needs it.
  Result<Run> seven = Explore("experiment-7");
  if (!seven.ok()) return seven.status();
  reports_[7] = seven->report;
  AEX_RETURN_IF_ERROR(Degradation());
  AEX_RETURN_IF_ERROR(FixedSequence());
  AEX_RETURN_IF_ERROR(Alignment());
  AEX_RETURN_IF_ERROR(Calibration());
  int met = 0;
  for (const Check& c : checks_) met += c.ok();
  md_ += "\n## All checks\n\n" + std::to_string(met) + " of " + std::to_string(checks_.size()) +
         " figures meet their aims.\n";
  for (const Check& c : checks_) {
    if (!c.ok()) md_ += "- not met: " + c.scene + ", " + c.Text() + "\n";
  }
  return Status::Ok();
}

}  // namespace

bool Check::ok() const {
  if (relation == "<=") return value <= aim + 1e-9;
  if (relation == ">=") return value >= aim - 1e-9;
  return std::abs(value - aim) < 1e-9;
}

std::string Check::Text() const {
  if (yes_no) {
    return (subject.empty() ? "" : subject + ": ") + what + (ok() ? " (met)" : " (NOT MET)");
  }
  const bool whole = value == std::round(value) && aim == std::round(aim);
  const std::string v = whole ? Num(value, 0) : Num(value, 2);
  const std::string a = whole ? Num(aim, 0) : Num(aim, 2);
  return (subject.empty() ? "" : subject + ": ") + what + " " + v + " " +
         (relation == "<="   ? "≤"
          : relation == ">=" ? "≥"
                             : "=") +
         " " + a + (ok() ? " (met)" : " (NOT MET)");
}

Result<Experiments> RunExperiments(const ExperimentsOptions& options) {
  Builder b(options);
  AEX_RETURN_IF_ERROR(b.Build());
  return b.Take();
}

}  // namespace aex::evidence
