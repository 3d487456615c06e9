#include "exploration/report.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "geometry/angles.h"
#include "geometry/box.h"
#include "geometry/ray.h"
#include "knowledge_sources/force/probe.h"

namespace aex::exploration {

namespace {

using namespace aex::blackboard;
using geometry::Vec3;
using nlohmann::json;

json Vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json NoFeatures(size_t surfaces) {
  return {{"surfaces", surfaces}, {"vertices", 0},     {"edges", 0},
          {"parallel_pairs", 0},  {"haptic_edges", 0}, {"haptic_edge_angles_deg", json::array()}};
}

// Edges the pad located, and the angles between consecutive ones of each face, in the order
// traced (around the face); `faces` gets each traced face's normal and the corners where those
// angles are, in the same order.
void HapticEdges(const State& s, EntityId object, json* features, json* faces) {
  int haptic = 0;
  json angles = json::array();
  for (EntityId surface : s.Children(object, EntityKind::kSurface)) {
    std::vector<geometry::Segment3> traced;
    for (EntityId e : s.Children(surface, EntityKind::kEdge)) {
      const Descriptor* pose = s.Current(e, "edge.pose");
      if (pose != nullptr && pose->provenance.sensor == "tactile")
        traced.push_back(std::get<geometry::Segment3>(pose->value));
    }
    haptic += static_cast<int>(traced.size());
    json corners = json::array();
    for (size_t i = 0; i + 1 < traced.size() + (traced.size() > 2 ? 1 : 0); ++i) {
      const geometry::Segment3& a = traced[i];
      const geometry::Segment3& b = traced[(i + 1) % traced.size()];
      // The angle between them at the vertex they share (a ends where b starts).
      const double c =
          std::clamp((a.a - a.b).normalized().dot((b.b - b.a).normalized()), -1.0, 1.0);
      angles.push_back(geometry::Degrees(std::acos(c)));
      corners.push_back(Vec(0.5 * (a.b + b.a)));
    }
    const Descriptor* plane = s.Current(surface, "surface.plane");
    if (!corners.empty() && plane != nullptr) {
      faces->push_back({{"normal", Vec(std::get<geometry::Plane>(plane->value).normal())},
                        {"corners", corners}});
    }
  }
  (*features)["haptic_edges"] = haptic;
  (*features)["haptic_edge_angles_deg"] = angles;
}

// The model's faces that no sensor measured (the box closes it there), each with why: what the view
// of the laser aimed at it found or which limit stopped it (object.views), the table for the base,
// else that no mechanism reached it.
json Unsensed(const State& s, EntityId o, const json& model) {
  json views = json::array();
  if (const Descriptor* v = s.Current(o, "object.views")) {
    views = json::parse(std::get<JsonText>(v->value).text, nullptr, false);
    if (!views.is_array()) views = json::array();
  }
  const auto vec = [](const json& j) {
    return j.is_array() && j.size() == 3 && j[0].is_number() && j[1].is_number() && j[2].is_number()
               ? Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>())
               : Vec3(Vec3::Zero());
  };
  std::set<size_t> bounding;  // planes that carry a face of the model
  for (const json& f : model["faces"]) {
    if (f.is_object() && f.contains("plane") && f["plane"].is_number_unsigned())
      bounding.insert(f["plane"].get<size_t>());
  }
  json out = json::array();
  for (size_t q = 0; q < model["planes"].size(); ++q) {
    const json& p = model["planes"][q];
    if (p.value("status", "") != "bounding_box" || !p.contains("normal") || !bounding.count(q))
      continue;
    const Vec3 n = vec(p["normal"]);
    const double offset = p.value("offset", 0.0);
    std::string reason;
    for (const json& w : views) {
      if (!w.is_object() || !w.contains("face") || !w["face"].is_object()) continue;
      const Vec3 wn = vec(w["face"].value("normal", json())),
                 wp = vec(w["face"].value("point", json()));
      if (wn.dot(n) < std::cos(geometry::Radians(10)) || std::abs(n.dot(wp) - offset) > 0.005)
        continue;
      const std::string outcome = w.value("outcome", "");
      reason = outcome == "impossible" || outcome == "unreachable" || outcome == "blocked"
                   ? w.value("reason", outcome)
                   : "a view of the laser aimed at it found " +
                         (outcome == "nothing" ? std::string("no face there")
                                               : "only faces measured elsewhere");
    }
    if (reason.empty())
      reason = n.z() < -0.99 ? "it rests on the table" : "no mechanism measured it";
    out.push_back({{"plane", q}, {"reason", reason}});
  }
  return out;
}

json ObjectJson(const State& s, EntityId o) {
  json obj;
  obj["id"] = s.entity(o)->label;
  const Descriptor* category = s.Current(o, "object.category");
  obj["category"] = category ? std::get<std::string>(category->value) : "unknown";
  const Descriptor* position = s.Current(o, "object.position");
  obj["position"] = position ? Vec(std::get<Vec3>(position->value)) : json(nullptr);
  if (const Descriptor* b = s.Current(o, "object.bbox")) {
    const geometry::Box3& box = std::get<geometry::Box3>(b->value);
    obj["bbox"] = {{"min", Vec(box.min())}, {"max", Vec(box.max())}};
  } else {
    obj["bbox"] = nullptr;
  }
  json model = nullptr;
  if (const Descriptor* m = s.Current(o, "object.model")) {
    const json stored = json::parse(std::get<JsonText>(m->value).text);
    model = {{"planes", json::array()}, {"vertices", stored["vertices"]}, {"faces", json::array()}};
    for (const json& p : stored["planes"]) {
      model["planes"].push_back(
          {{"normal", p["normal"]}, {"offset", p["offset"]}, {"status", p["status"]}});
    }
    for (const json& f : stored["faces"]) model["faces"].push_back(f["loop"]);
    obj["unsensed"] = Unsensed(s, o, stored);
    obj["features"] = NoFeatures(0);
    for (const char* k : {"surfaces", "vertices", "edges", "parallel_pairs"})
      obj["features"][k] = stored["features"][k];
  } else {
    obj["features"] = NoFeatures(s.Children(o, EntityKind::kSurface).size());
  }
  const Descriptor* stiffness = s.Current(o, "object.compliance");
  obj["stiffness_n_per_m"] = stiffness ? json(std::get<double>(stiffness->value)) : json(nullptr);
  obj["haptic_faces"] = json::array();
  HapticEdges(s, o, &obj["features"], &obj["haptic_faces"]);
  // Found moved (vision.check_pose): by how much, what gave it away, the entity it was.
  if (const Descriptor* c = s.Current(o, "object.pose_check")) {
    const json check = json::parse(std::get<JsonText>(c->value).text, nullptr, false);
    if (check.is_object() && check.value("moved", false)) {
      const json& shift = check["shift_m"];
      obj["moved"] = {{"shift_mm", {1000 * shift[0].get<double>(), 1000 * shift[1].get<double>()}},
                      {"detected", check["doubt"].value("detected", "")},
                      {"from_entity", check["from"]},
                      {"superseded", check["superseded"]}};
    }
  }
  // A thin object is modelled by its composite tactile imprint, not a solid
  // (docs/report-format.md): what the modeler closed in its box is no model of it.
  if (obj["category"] == "thin") {
    model = nullptr;
    obj["features"] = NoFeatures(0);
    obj["haptic_faces"] = json::array();
  }
  obj["model"] = model;
  obj["imprint"] = nullptr;
  if (const Descriptor* imprint = s.Current(o, "object.imprint")) {
    const json stored = json::parse(std::get<JsonText>(imprint->value).text);
    obj["imprint"] = {{"outline", stored["outline"]},
                      {"area_m2", stored["area_m2"]},
                      {"length_m", stored["length_m"]},
                      {"width_m", stored["width_m"]},
                      {"image_png_base64", stored["image_png_base64"]},
                      {"presses", stored["presses"]},
                      {"complete", stored["complete"]}};
  }
  return obj;
}

// theta (the normal's azimuth, 0-360) and phi (its angle from the vertical), in degrees: the
// two angles of Table 4.3 that turn the tool onto the normal.
json ThetaPhi(const Vec3& n) {
  double theta = geometry::Degrees(std::atan2(n.y(), n.x()));
  if (theta < 0) theta += 360;
  return {{"theta_deg", theta},
          {"phi_deg", geometry::Degrees(std::acos(std::clamp(n.z(), -1.0, 1.0)))}};
}

double AngleDeg(const Vec3& a, const Vec3& b) {
  return geometry::Degrees(knowledge_sources::force::AngleBetween(a, b));
}

std::optional<Vec3> VecOf(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) return std::nullopt;
  const json& v = j[key];
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    return std::nullopt;
  return Vec3(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
}

// The wrist's calibration on the blackboard (force.calibration's "workspace.force_calibration")
// and how it stands now; with truth, the true factors and each tested face's true normal
// (Table 4.3's physically measured column).
json ForceCalibrationJson(const State& s, const Truth* truth, double now_s) {
  using knowledge_sources::force::StoredCalibration;
  const StoredCalibration stored = knowledge_sources::force::ReadCalibration(s, now_s);
  json out = {{"state", stored.state == StoredCalibration::State::kFresh   ? "calibrated"
                        : stored.state == StoredCalibration::State::kStale ? "stale"
                                                                           : "uncalibrated"},
              {"why", stored.why}};
  if (stored.state == StoredCalibration::State::kNone) return out;
  const Descriptor* newest = stored.descriptor;
  const json c = json::parse(std::get<JsonText>(newest->value).text);
  for (const char* key :
       {"date", "valid_days", "scale", "friction_mu", "residual_deg", "worst_deg", "samples"})
    if (c.contains(key)) out[key] = c[key];
  out["training_faces"] =
      c.contains("training") && c["training"].is_array() ? c["training"].size() : 0;
  // The tests' faces are this blackboard's only where the calibration was made here (one
  // carried in from another cell's names that cell's entities).
  const bool made_here = newest->provenance.knowledge_source == "force.calibration";
  out["made_here"] = made_here;
  json tests = json::array();
  const json none = json::array();
  for (const json& t : c.contains("test") && c["test"].is_array() ? c["test"] : none) {
    const std::optional<Vec3> position = VecOf(t, "position"), force = VecOf(t, "force"),
                              known = VecOf(t, "known");
    if (!position || !force || !known) continue;
    json row;
    row["position"] = ThetaPhi(*position);
    row["force"] = ThetaPhi(*force);
    row["known"] = ThetaPhi(*known);
    row["position_off_known_deg"] = AngleDeg(*position, *known);
    row["force_off_known_deg"] = AngleDeg(*force, *known);
    const Entity* object = made_here && t.contains("object") && t["object"].is_number_integer()
                               ? s.entity(t["object"].get<EntityId>())
                               : nullptr;
    const Descriptor* p = object != nullptr ? s.Current(object->id, "object.position") : nullptr;
    if (truth != nullptr && p != nullptr) {
      if (const std::optional<int> index = truth->Nearest(std::get<Vec3>(p->value))) {
        if (const std::optional<Vec3> n = truth->FaceNormal(*index, *known)) {
          row["truth"] = ThetaPhi(*n);
          row["position_error_deg"] = AngleDeg(*position, *n);
          row["force_error_deg"] = AngleDeg(*force, *n);
        }
      }
    }
    tests.push_back(row);
  }
  out["test"] = tests;
  if (truth != nullptr) out["truth"] = json::parse(truth->ForceSensorJson());
  return out;
}

}  // namespace

Result<geometry::Polyhedron> ModelPolyhedron(const std::string& model_json) {
  const json j = json::parse(model_json, nullptr, false);
  if (!j.is_object() || !j["vertices"].is_array() || !j["planes"].is_array() ||
      !j["faces"].is_array())
    return Corrupt("a stored model is not an object with vertices, planes and faces");
  geometry::Polyhedron p;
  for (const json& v : j["vertices"]) p.vertices.emplace_back(v[0], v[1], v[2]);
  for (const json& q : j["planes"]) {
    Result<geometry::Plane> plane = geometry::Plane::Create(
        Vec3(q["normal"][0], q["normal"][1], q["normal"][2]), q["offset"].get<double>());
    if (!plane.ok()) return Corrupt("a stored model's plane is not valid");
    p.planes.push_back(*plane);
  }
  for (const json& f : j["faces"])
    p.faces.push_back({f["plane"].get<int>(), f["loop"].get<std::vector<int>>(), false});
  return p;
}

Result<geometry::Polyhedron> StoredModel(const State& s, EntityId object) {
  const Entity* e = s.entity(object);
  if (e == nullptr || e->kind != EntityKind::kObject) {
    return NotFound("entity " + std::to_string(object) + " is not an object on the blackboard");
  }
  const Descriptor* m = s.Current(object, "object.model");
  if (m == nullptr) return NotFound("object " + std::to_string(object) + " has no model yet");
  Result<geometry::Polyhedron> p = ModelPolyhedron(std::get<JsonText>(m->value).text);
  if (!p.ok()) return p.status().WithContext("object " + std::to_string(object));
  return p;
}

Result<std::string> BuildReport(const State& s, SessionId session, const Truth* truth) {
  if (session == 0) session = static_cast<SessionId>(s.session_count());
  const Session* info = s.session(session);
  if (info == nullptr) {
    return NotFound("the blackboard has no session " + std::to_string(session) + " (it holds " +
                    std::to_string(s.session_count()) + ")");
  }
  json report;
  report["format"] = "aex-report/1";
  report["scene"] = info->name;

  // What was done: every action of the session but the operator's workspace.
  std::map<std::string, int> by_sensor, by_ks;
  std::set<std::string> sensors_used;
  int total = 0, failed = 0;
  double robot_s = 0;
  for (size_t id = 1; id <= s.action_count(); ++id) {
    const Action* a = s.action(static_cast<ActionId>(id));
    if (a->session != session || a->knowledge_source == "operator.workspace") continue;
    ++total;
    ++by_ks[a->knowledge_source];
    if (a->sensor != "none") ++by_sensor[a->sensor], sensors_used.insert(a->sensor);
    failed += a->state == ActionState::kFailed || a->state == ActionState::kInterrupted;
    robot_s += a->robot_time_s;
  }
  report["sensors_used"] = sensors_used;

  report["objects"] = json::array();
  std::set<int> matched;
  for (EntityId o : s.EntitiesOfKind(EntityKind::kObject)) {
    const Entity* object = s.entity(o);
    const Entity* workspace = s.entity(object->parent);
    const Action* found_by = workspace != nullptr ? s.action(workspace->action) : nullptr;
    if (found_by != nullptr && found_by->session != session) continue;  // another session's
    // An object found to be part of another (its position rejected) is no object.
    if (s.Current(o, "object.position") == nullptr && !s.History(o, "object.position").empty())
      continue;
    json obj = ObjectJson(s, o);
    if (truth != nullptr && !obj["position"].is_null()) {
      const json& p = obj["position"];
      if (const std::optional<int> best = truth->Nearest(Vec3(p[0], p[1], p[2]))) {
        obj["truth"] = json::parse(truth->CompareJson(*best, obj.dump()));
        matched.insert(*best);
      }
    }
    report["objects"].push_back(obj);
  }
  if (truth != nullptr) {
    report["missed_truth_objects"] = json::array();
    const std::vector<std::string> ids = truth->ids();
    for (size_t i = 0; i < ids.size(); ++i) {
      if (!matched.count(static_cast<int>(i))) report["missed_truth_objects"].push_back(ids[i]);
    }
  }
  report["actions"] = {{"total", total},
                       {"failed", failed},
                       {"by_sensor", by_sensor},
                       {"by_knowledge_source", by_ks}};

  // How it ended: the last stop the session recorded (a decision that ran nothing).
  double compute_s = 0;
  json stop = nullptr;
  int decisions = 0;
  for (size_t id = 1; id <= s.decision_count(); ++id) {
    const Decision* d = s.decision(static_cast<DecisionId>(id));
    if (d->session != session) continue;
    ++decisions;
    if (!d->knowledge_source.empty()) continue;
    const json e = json::parse(d->explanation_json, nullptr, false);
    if (!e.is_object() || !e.contains("stop")) continue;
    stop = e;
    compute_s += e.value("compute_s", 0.0);
  }
  report["time"] = {{"robot_s", robot_s}, {"compute_s", compute_s}};
  report["stop_reason"] = stop.is_null() ? "running" : stop["stop"];
  report["mode"] = stop.is_null() ? "auto" : stop.value("mode", "auto");
  report["degraded"] = stop.is_null() ? json::object() : stop.value("degraded", json::object());
  report["decisions"] = decisions;
  report["force_calibration"] = ForceCalibrationJson(
      s, truth,
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count());
  if (!stop.is_null() && !stop.value("reloads", json::array()).empty())
    report["reloads"] = stop["reloads"];
  return report.dump(2);
}

}  // namespace aex::exploration
