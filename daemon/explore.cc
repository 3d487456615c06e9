#include "daemon/explore.h"

#include <ctime>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>

#include "blackboard/blackboard.h"
#include "drivers/sim/workcell.h"
#include "knowledge_sources/integration/integrate.h"
#include "knowledge_sources/plugin_loader.h"
#include "scheduler/controller.h"

namespace aex::daemon {

namespace {

using namespace aex::blackboard;
using geometry::Vec3;
using nlohmann::json;

json Vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

struct OrderStep {
  std::string knowledge_source;
  bool each = true;
};

Result<std::vector<OrderStep>> LoadOrder(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound(path + ": cannot read the order file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    return InvalidArgument(path + ": malformed JSON (" + std::string(e.what()) + ")");
  }
  if (!j.is_object() || j.value("format", "") != "aex-order/1" || !j.contains("steps") || !j["steps"].is_array()) {
    return InvalidArgument(path + ": expected {\"format\": \"aex-order/1\", \"steps\": [...]}");
  }
  std::vector<OrderStep> steps;
  for (size_t i = 0; i < j["steps"].size(); ++i) {
    const json& s = j["steps"][i];
    const std::string where = path + ": steps[" + std::to_string(i) + "]";
    if (!s.is_object() || !s.contains("knowledge_source") || !s["knowledge_source"].is_string()) {
      return InvalidArgument(where + ": expected {\"knowledge_source\": NAME, \"targets\": \"each\" or \"first\"}");
    }
    OrderStep step;
    step.knowledge_source = s["knowledge_source"];
    const std::string targets = s.value("targets", "each");
    if (targets != "each" && targets != "first") {
      return InvalidArgument(where + ": 'targets' must be \"each\" or \"first\", got \"" + targets + "\"");
    }
    step.each = targets == "each";
    steps.push_back(step);
  }
  return steps;
}

// Model-to-truth comparison for the report.
json TruthJson(const drivers::sim::TruthObject& truth, const json& model, const drivers::sim::World& world, int index) {
  json t = {{"id", truth.id},
            {"features", {{"surfaces", truth.surfaces}, {"vertices", truth.vertices}, {"edges", truth.edges},
                          {"parallel_pairs", truth.parallel_pairs}}}};
  if (model.is_null()) return t;
  double sum = 0, worst = 0;
  int n = 0;
  std::vector<geometry::Plane> planes;
  for (const json& p : model["planes"]) {
    const Vec3 normal(p["normal"][0], p["normal"][1], p["normal"][2]);
    Result<geometry::Plane> plane = geometry::Plane::Create(normal.normalized(), p["offset"].get<double>());
    if (!plane.ok()) continue;
    planes.push_back(*plane);
    if (p.value("status", "") == "bounding_box") continue;
    double best = 180;
    for (const geometry::Plane& q : truth.polyhedron.planes) best = std::min(best, plane->AngleTo(q) * 180 / M_PI);
    sum += best;
    worst = std::max(worst, best);
    ++n;
  }
  double sq = 0;
  int m = 0;
  for (const json& v : model["vertices"]) {
    const Vec3 x(v[0], v[1], v[2]);
    double best = 1e9;
    for (const Vec3& y : truth.polyhedron.vertices) best = std::min(best, (x - y).norm());
    sq += best * best;
    ++m;
  }
  // Volume overlap by sampling the union of both boxes (the model as its half-spaces).
  geometry::Box3 box = truth.polyhedron.Bounds();
  for (const json& v : model["vertices"]) box.Extend(Vec3(v[0], v[1], v[2]));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  int inter = 0, uni = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 x = box.min() + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(box.Size());
    bool in_model = !planes.empty();
    for (const geometry::Plane& p : planes) in_model = in_model && p.SignedDistance(x) <= 0;
    int which = -1;
    const bool in_truth = world.InsideObject(x, 0.0, &which) && which == index;
    inter += in_model && in_truth;
    uni += in_model || in_truth;
  }
  t["errors"] = {{"normal_deg_mean", n > 0 ? sum / n : 0.0}, {"normal_deg_max", worst},
                 {"vertex_mm_rms", m > 0 ? 1000 * std::sqrt(sq / m) : 0.0},
                 {"volume_iou", uni > 0 ? static_cast<double>(inter) / uni : 0.0}};
  return t;
}

}  // namespace

Result<ExploreResult> Explore(const ExploreOptions& options) {
  const std::clock_t cpu_start = std::clock();
  Result<scheduler::Rulebook> rules = scheduler::Rulebook::LoadDirectory(options.rules_dir);
  if (!rules.ok()) return rules.status();
  Result<scheduler::SchedulingPolicy> policy =
      scheduler::LoadSchedulingPolicy(options.rules_dir + "/scheduling.json", *rules);
  if (!policy.ok()) return policy.status();
  const std::optional<scheduler::Mode> mode = scheduler::ParseMode(options.mode);
  if (!mode) return InvalidArgument("unknown mode '" + options.mode + "'; expected auto, operator or step");
  std::vector<OrderStep> order;
  if (!options.order_path.empty()) {
    Result<std::vector<OrderStep>> o = LoadOrder(options.order_path);
    if (!o.ok()) return o.status();
    order = *o;
  } else if (*mode != scheduler::Mode::kAuto) {
    return InvalidArgument("mode '" + options.mode + "' waits for an operator; a one-shot exploration needs --order "
                           "(or use mode auto)");
  }
  const std::string profiles_path = options.rules_dir + "/sensor_profiles.json";
  Result<drivers::sim::ProfileKeys> keys = drivers::sim::LoadProfileKeys(profiles_path);
  if (!keys.ok()) return keys.status();
  Result<drivers::sim::Scene> scene = drivers::sim::LoadSceneFile(options.scene_path, *keys);
  if (!scene.ok()) return scene.status();
  Result<std::unique_ptr<drivers::sim::Workcell>> cell_or = drivers::sim::Workcell::Open(*scene, profiles_path);
  if (!cell_or.ok()) return cell_or.status();
  drivers::sim::Workcell& cell = **cell_or;
  const knowledge_sources::Devices devices{cell.arm.get(), cell.camera.get(), cell.laser.get(), cell.pad.get(),
                                           cell.wrist.get()};

  knowledge_sources::PluginRegistry registry;
  std::ostringstream summary;
  for (const std::string& refusal : registry.LoadDirectory(options.plugin_dir, *rules)) summary << refusal << "\n";
  if (registry.knowledge_sources().empty()) {
    return FailedPrecondition(options.plugin_dir + ": no knowledge-source plugins loaded");
  }
  for (const OrderStep& step : order) {
    bool known = false;
    for (const auto& ks : registry.knowledge_sources()) known = known || ks->spec().name == step.knowledge_source;
    if (!known) return InvalidArgument(options.order_path + ": unknown knowledge source '" + step.knowledge_source + "'");
  }

  BlackboardOptions bb_options;
  AEX_RETURN_IF_ERROR(rules->RegisterDescriptors(&bb_options.registry));
  Result<std::unique_ptr<Blackboard>> bb_or = options.db_path.empty()
                                                  ? Result<std::unique_ptr<Blackboard>>(Blackboard::OpenInMemory(std::move(bb_options)))
                                                  : Blackboard::OpenFile(options.db_path, std::move(bb_options));
  if (!bb_or.ok()) return bb_or.status();
  Blackboard& bb = **bb_or;
  Result<SessionId> session = bb.StartSession(cell.scene.name);
  if (!session.ok()) return session.status();
  {
    Result<ActionId> setup = bb.BeginAction({*session, "operator.workspace", "none", 0});
    if (!setup.ok()) return setup.status();
    ActionBatch ws;
    EntityRef w = ws.NewEntity(EntityKind::kWorkspace, {}, "cell");
    ws.PostDescriptor(w, "workspace.bounds", cell.scene.workspace);
    Result<CommitReceipt> r = bb.Commit(*setup, std::move(ws));
    if (!r.ok()) return r.status();
  }

  scheduler::Controller controller(&*rules, *policy, order.empty() ? scheduler::Mode::kAuto : scheduler::Mode::kOperator);
  for (const scheduler::SensorRule& s : rules->sensors()) {
    const drivers::Health h = cell.SensorHealth(s.name);
    if (h.state == drivers::HealthState::kUnavailable || h.state == drivers::HealthState::kFailed) {
      controller.SetSensorUsable(s.name, false, "the device reports " + std::string(drivers::Name(h.state)) +
                                                    (h.reason.empty() ? "" : ": " + h.reason));
    }
  }
  for (const std::string& s : options.disabled) {
    if (rules->sensor(s) == nullptr) {
      return InvalidArgument("--disable: unknown sensor '" + s + "'; expected one of rules/sensors.json");
    }
    controller.SetSensorUsable(s, false, "disabled on the command line");
  }

  std::map<std::string, int> by_sensor, by_ks;
  int total = 0, failed = 0;
  double robot_s = 0;
  std::set<std::string> sensors_used;
  size_t order_index = 0;
  std::set<EntityId> done_in_step;
  std::string stop;
  json reloads = json::array();
  // The sensors on the arm cannot work on an object the arm cannot get over: checked with the
  // tool straight down 15 cm over the object's position, before the activation is rated.
  const auto reach = [&cell](const State& at, EntityId target, const std::string& sensor) -> std::string {
    if (sensor == "none" || sensor == "vision") return "";
    const Entity* object = at.AncestorOfKind(target, EntityKind::kObject);
    const Descriptor* p = object != nullptr ? at.Current(object->id, "object.position") : nullptr;
    if (p == nullptr) return "";
    const Vec3 x = std::get<Vec3>(p->value);
    std::string why;
    if (cell.arm->Reachable(geometry::Pose::FromRpy(x + Vec3(0, 0, 0.15), M_PI, 0, 0), &why)) return "";
    return why;
  };
  const auto offered = [&registry, &reach](const State& at) {
    std::vector<scheduler::Candidate> out;
    for (const auto& ks : registry.knowledge_sources()) {
      for (EntityId t : ks->Targets(at)) {
        out.push_back({ks->spec().name, ks->spec().sensor, t, ks->spec().produces, reach(at, t, ks->spec().sensor)});
      }
    }
    return out;
  };
  // Asks the hook in; a reload it requests is made here (a rules file with a mistake is
  // refused with why, and the rules in force stay).
  const auto intervene = [&](const scheduler::Activation* chosen) {
    if (!options.intervene) return;
    Intervention in;
    in.controller = &controller;
    in.arm = cell.arm.get();
    in.actions = controller.actions();
    in.chosen = chosen;
    options.intervene(in);
    if (!in.reload) return;
    Result<scheduler::SchedulingPolicy> again =
        scheduler::LoadSchedulingPolicy(options.rules_dir + "/scheduling.json", *rules);
    if (again.ok()) {
      controller.Reload(*again, "operator");
      reloads.push_back({{"after_actions", total}, {"ok", true}});
      summary << "   rules reloaded\n";
    } else {
      reloads.push_back({{"after_actions", total}, {"ok", false}, {"error", again.status().message()}});
      summary << "   rules reload refused, the rules in force stay: " << again.status().message() << "\n";
    }
  };
  // The devices' own health after each action: a failed one is unusable at once, a degraded
  // one (dropouts, timeouts) is reported.
  const auto poll_health = [&]() {
    for (const scheduler::SensorRule& sr : rules->sensors()) {
      const drivers::Health h = cell.SensorHealth(sr.name);
      const std::string what = "the device reports " + std::string(drivers::Name(h.state)) +
                               (h.reason.empty() ? "" : ": " + h.reason);
      if (h.state == drivers::HealthState::kUnavailable || h.state == drivers::HealthState::kFailed) {
        if (controller.sensors().at(sr.name).usable) controller.SetSensorUsable(sr.name, false, what);
      } else if (h.state == drivers::HealthState::kDegraded) {
        controller.NoteSensorDegraded(sr.name, what);
      }
    }
  };
  while (true) {
    intervene(nullptr);
    Snapshot state = bb.snapshot();
    std::vector<scheduler::Candidate> candidates = offered(*state);
    if (!order.empty()) {
      // Replay the order: the step's next target not yet run in this step.
      bool chose = false;
      while (order_index < order.size() && !chose) {
        const OrderStep& step = order[order_index];
        const scheduler::Agenda agenda = controller.Rate(*state, candidates);
        for (const scheduler::Activation& a : agenda.activations) {
          if (a.knowledge_source == step.knowledge_source && !done_in_step.count(a.target)) {
            AEX_RETURN_IF_ERROR(controller.Choose(a.knowledge_source, a.target, "order", options.order_path));
            done_in_step.insert(a.target);
            chose = true;
            break;
          }
        }
        if (!chose || !step.each) {  // this step is over
          ++order_index;
          done_in_step.clear();
        }
      }
      if (!chose) {
        stop = "the fixed order is done";
        break;
      }
    }
    scheduler::Choice choice = controller.Decide(*state, candidates);
    if (!choice.stop_reason.empty()) {
      stop = choice.stop_reason;
      break;
    }
    if (!choice.run) {
      stop = "waiting for an operator, and none is connected";
      break;
    }
    const scheduler::Activation& a = *choice.run;
    intervene(&a);
    // The check once more just before the run, on the blackboard and the overrides as they are now.
    {
      Snapshot now = bb.snapshot();
      std::string why;
      if (!controller.StillHolds(a, *now, offered(*now), &why)) {
        summary << "   " << a.knowledge_source << " on " << a.target << " no longer holds (" << why
                << "); deciding again\n";
        continue;
      }
    }
    knowledge_sources::KnowledgeSource* ks = nullptr;
    for (const auto& k : registry.knowledge_sources()) {
      if (k->spec().name == a.knowledge_source) ks = k.get();
    }
    Result<ActionId> action = bb.BeginAction({*session, a.knowledge_source, a.sensor, a.target});
    if (!action.ok()) return action.status();
    Decision d;
    d.session = *session;
    d.chooser = choice.chooser;
    d.knowledge_source = a.knowledge_source;
    d.target = a.target;
    d.action = *action;
    d.explanation_json = choice.explanation_json;
    if (Result<DecisionId> rec = bb.RecordDecision(d); !rec.ok()) return rec.status();
    ActionBatch batch;
    ks->Run(a.target, *state, devices, &batch);
    scheduler::Outcome outcome{batch.failed(), batch.reason(), batch.posts().size(), batch.robot_time_s()};
    Result<CommitReceipt> committed = bb.Commit(*action, std::move(batch));
    if (!committed.ok()) {
      // The knowledge source posted something the blackboard refuses: a failed action.
      outcome = {true, "refused by the blackboard: " + committed.status().message(), 0, outcome.robot_time_s};
      ActionBatch fail;
      fail.Fail(outcome.reason);
      if (Result<CommitReceipt> f = bb.Commit(*action, std::move(fail)); !f.ok()) return f.status();
    }
    ++total;
    ++by_ks[a.knowledge_source];
    if (a.sensor != "none") ++by_sensor[a.sensor], sensors_used.insert(a.sensor);
    failed += outcome.failed ? 1 : 0;
    robot_s += outcome.robot_time_s;
    summary << total << ". " << a.knowledge_source << " on " << a.target << " (" << choice.chooser << ", rating "
            << a.rating << "): " << (outcome.failed ? "failed: " + outcome.reason : "ok") << "\n";
    Snapshot after = bb.snapshot();
    // Data integration for the touched object once it has planes to model.
    const Entity* object = after->AncestorOfKind(a.target, EntityKind::kObject);
    if (!outcome.failed && object != nullptr) {
      int planes = 0;
      for (EntityId s : after->Children(object->id, EntityKind::kSurface)) planes += after->Current(s, "surface.plane") != nullptr;
      if (planes >= 1) {
        Result<knowledge_sources::integration::Outcome> fused =
            knowledge_sources::integration::IntegrateObject(bb, *session, object->id);
        if (fused.ok()) {
          ++total;
          ++by_ks[knowledge_sources::integration::kName];
        } else {
          summary << "   integration failed: " << fused.status().message() << "\n";
        }
      }
    }
    controller.Record(a, outcome, *bb.snapshot());
    poll_health();
  }
  summary << "stopped: " << stop << "\n";

  // The report (spec/report.md).
  Snapshot s = bb.snapshot();
  json report;
  report["format"] = "aex-report/1";
  report["scene"] = cell.scene.name;
  report["sensors_used"] = json::array();
  for (const std::string& name : sensors_used) report["sensors_used"].push_back(name);
  report["objects"] = json::array();
  std::vector<drivers::sim::TruthObject> truths;
  for (const drivers::sim::SceneObject& o : cell.scene.objects) {
    Result<drivers::sim::TruthObject> t = drivers::sim::GroundTruth(o);
    if (!t.ok()) return t.status();
    truths.push_back(*t);
  }
  std::set<int> matched;
  for (EntityId o : s->EntitiesOfKind(EntityKind::kObject)) {
    json obj;
    obj["id"] = s->entity(o)->label;
    const Descriptor* category = s->Current(o, "object.category");
    obj["category"] = category ? std::get<std::string>(category->value) : "unknown";
    const Descriptor* position = s->Current(o, "object.position");
    obj["position"] = position ? Vec(std::get<Vec3>(position->value)) : json(nullptr);
    if (const Descriptor* b = s->Current(o, "object.bbox")) {
      const geometry::Box3& box = std::get<geometry::Box3>(b->value);
      obj["bbox"] = {{"min", Vec(box.min())}, {"max", Vec(box.max())}};
    } else {
      obj["bbox"] = nullptr;
    }
    json model = nullptr;
    if (const Descriptor* m = s->Current(o, "object.model")) {
      const json stored = json::parse(std::get<JsonText>(m->value).text);
      model = {{"planes", json::array()}, {"vertices", stored["vertices"]}, {"faces", json::array()}};
      for (const json& p : stored["planes"]) {
        model["planes"].push_back({{"normal", p["normal"]}, {"offset", p["offset"]}, {"status", p["status"]}});
      }
      for (const json& f : stored["faces"]) model["faces"].push_back(f["loop"]);
      obj["features"] = {{"surfaces", stored["features"]["surfaces"]},
                         {"vertices", stored["features"]["vertices"]},
                         {"edges", stored["features"]["edges"]},
                         {"parallel_pairs", stored["features"]["parallel_pairs"]},
                         {"haptic_edges", 0},
                         {"haptic_edge_angles_deg", json::array()}};
    } else {
      obj["features"] = {{"surfaces", s->Children(o, EntityKind::kSurface).size()}, {"vertices", 0}, {"edges", 0},
                         {"parallel_pairs", 0}, {"haptic_edges", 0}, {"haptic_edge_angles_deg", json::array()}};
    }
    // Edges the pad located, and the angles between consecutive ones of each face, in the
    // order traced (around the face).
    {
      int haptic = 0;
      json angles = json::array();
      for (EntityId surface : s->Children(o, EntityKind::kSurface)) {
        std::vector<geometry::Segment3> traced;
        for (EntityId e : s->Children(surface, EntityKind::kEdge)) {
          const Descriptor* pose = s->Current(e, "edge.pose");
          if (pose != nullptr && pose->provenance.sensor == "tactile") traced.push_back(std::get<geometry::Segment3>(pose->value));
        }
        haptic += static_cast<int>(traced.size());
        for (size_t i = 0; i + 1 < traced.size() + (traced.size() > 2 ? 1 : 0); ++i) {
          const geometry::Segment3& a = traced[i];
          const geometry::Segment3& b = traced[(i + 1) % traced.size()];
          // The angle between them at the vertex they share (a ends where b starts).
          const double c = std::clamp((a.a - a.b).normalized().dot((b.b - b.a).normalized()), -1.0, 1.0);
          angles.push_back(std::acos(c) * 180 / M_PI);
        }
      }
      obj["features"]["haptic_edges"] = haptic;
      obj["features"]["haptic_edge_angles_deg"] = angles;
    }
    // A thin object is modelled by its composite tactile imprint, not a solid (spec/report.md):
    // what the modeler closed in its box is no model of it.
    if (obj["category"] == "thin") {
      model = nullptr;
      obj["features"] = {{"surfaces", 0}, {"vertices", 0}, {"edges", 0}, {"parallel_pairs", 0}, {"haptic_edges", 0},
                         {"haptic_edge_angles_deg", json::array()}};
    }
    obj["model"] = model;
    obj["imprint"] = nullptr;
    if (const Descriptor* imprint = s->Current(o, "object.imprint")) {
      const json stored = json::parse(std::get<JsonText>(imprint->value).text);
      obj["imprint"] = {{"outline", stored["outline"]}, {"area_m2", stored["area_m2"]},
                        {"length_m", stored["length_m"]}, {"width_m", stored["width_m"]},
                        {"image_png_base64", stored["image_png_base64"]}, {"presses", stored["presses"]},
                        {"complete", stored["complete"]}};
    }
    if (position != nullptr) {
      const Vec3 p = std::get<Vec3>(position->value);
      int best = -1;
      double best_d = 1e9;
      for (size_t i = 0; i < truths.size(); ++i) {
        const double dist = (truths[i].centroid - p).head<2>().norm();
        if (dist < best_d) best_d = dist, best = static_cast<int>(i);
      }
      if (best >= 0) {
        obj["truth"] = TruthJson(truths[best], model, *cell.world, best);
        if (!obj["imprint"].is_null()) {
          // A thin object is a prism: its footprint is its volume over its height.
          const drivers::sim::TruthObject& t = truths[best];
          const double area = t.volume_m3 / std::max(1e-9, t.polyhedron.Bounds().Size().z());
          obj["truth"]["footprint_m2"] = area;
          obj["truth"]["errors"]["imprint_area_rel"] = std::abs(obj["imprint"]["area_m2"].get<double>() - area) / area;
        }
        matched.insert(best);
      }
    }
    report["objects"].push_back(obj);
  }
  report["missed_truth_objects"] = json::array();
  for (size_t i = 0; i < truths.size(); ++i) {
    if (!matched.count(static_cast<int>(i))) report["missed_truth_objects"].push_back(truths[i].id);
  }
  report["actions"] = {{"total", total}, {"failed", failed}, {"by_sensor", by_sensor}, {"by_knowledge_source", by_ks}};
  report["time"] = {{"robot_s", robot_s},
                    {"compute_s", static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC}};
  report["stop_reason"] = stop;
  report["mode"] = order.empty() ? "auto" : "order";
  json degraded = json::object();
  for (const auto& [sensor, why] : controller.degraded()) degraded[sensor] = why;
  report["degraded"] = degraded;
  report["decisions"] = s->decision_count();
  if (!reloads.empty()) report["reloads"] = reloads;
  ExploreResult result;
  result.report_json = report.dump(2);
  result.summary = summary.str();
  return result;
}

}  // namespace aex::daemon
