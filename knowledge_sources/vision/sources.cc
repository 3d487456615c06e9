#include "knowledge_sources/vision/sources.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "knowledge_sources/common/post_objects.h"
#include "knowledge_sources/common/retry.h"
#include "knowledge_sources/knowledge_source.h"
#include "knowledge_sources/vision/localize.h"

namespace aex::knowledge_sources::vision {

namespace {

using namespace aex::blackboard;
using geometry::Vec3;

blackboard::Observation GreyObservation(const drivers::GreyImage& img, const char* kind,
                                        const geometry::Pose& pose) {
  blackboard::Observation o;
  o.info.kind = kind;
  o.info.sensor = "vision";
  o.info.encoding = "pgm";
  o.info.sensor_pose = pose;
  o.info.meta_json = nlohmann::json{{"width", img.width}, {"height", img.height}}.dump();
  const std::string header =
      "P5 " + std::to_string(img.width) + " " + std::to_string(img.height) + " 255\n";
  o.data.assign(header.begin(), header.end());
  o.data.insert(o.data.end(), img.pixels.begin(), img.pixels.end());
  return o;
}

// Seen from above: a few millimetres in x and y; the height is not known yet.
const std::vector<double> kSeenCovariance = {2.5e-5, 0, 0, 0, 2.5e-5, 0, 0, 0, 1e-2};

// One image of the workspace, localised (reference section 4.1), the image and its thresholded
// image kept as observations; nothing (the batch failed with why) when the camera cannot.
std::optional<Localization> Look(const State& state, EntityId workspace, const Devices& devices,
                                 ActionBatch* batch) {
  if (devices.camera == nullptr) {
    batch->Fail(FailureKind::kSensorFault, "sensor failed: no camera in this cell");
    return std::nullopt;
  }
  double table_z = 0.0;
  LocalizeOptions options;
  if (const Descriptor* b = state.Current(workspace, "workspace.bounds")) {
    const geometry::Box3& box = std::get<geometry::Box3>(b->value);
    table_z = box.min().z();
    // 2 mm inside its edges: the pixels the table's edge crosses are part floor.
    options.table_area.Extend(geometry::Vec2(box.min().x() + 0.002, box.min().y() + 0.002));
    options.table_area.Extend(geometry::Vec2(box.max().x() - 0.002, box.max().y() - 0.002));
  }
  Result<drivers::CameraFrame> frame = RetryOnTimeout([&] { return devices.camera->Capture(); });
  if (!frame.ok()) {
    batch->Fail(FailureKind::kSensorFault, "sensor failed: " + frame.status().message());
    return std::nullopt;
  }
  batch->set_robot_time_s(0.1);
  batch->AddObservation(GreyObservation(frame->image, "image", frame->base_T_camera));
  Result<Localization> found = LocalizeObjects(*frame, table_z, options);
  if (!found.ok()) {
    batch->Fail(FailureKind::kNoResult, found.status().message());
    return std::nullopt;
  }
  batch->AddObservation(
      GreyObservation(found->thresholded, "thresholded_image", frame->base_T_camera));
  return std::move(*found);
}

class LocalizeObjectsSource final : public KnowledgeSource {
 public:
  LocalizeObjectsSource()
      : spec_{"vision.localize_objects",
              "vision",
              {},
              {"workspace.object_count", "workspace.relative_positions", "object.position",
               "object.bbox"}} {}

  const Spec& spec() const override { return spec_; }

  // Workspaces not yet looked at.
  std::vector<EntityId> Targets(const State& state) const override {
    std::vector<EntityId> out;
    for (EntityId w : state.EntitiesOfKind(EntityKind::kWorkspace)) {
      if (state.Current(w, "workspace.object_count") == nullptr) out.push_back(w);
    }
    return out;
  }

  void Run(EntityId workspace, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    std::optional<Localization> found = Look(state, workspace, devices, batch);
    if (!found) return;
    std::vector<FoundEntity> found_objects;
    for (const Region& r : found->regions) found_objects.push_back({r.position, r.bbox});
    PostFoundObjects(workspace, found_objects, kSeenCovariance, 0.9, batch);
  }

 private:
  Spec spec_;
};

// --- vision.check_pose ------------------------------------------------------------------------

// The newest descriptor `name` of `object` that the camera gave (live or not), or null.
const Descriptor* LastSeen(const State& state, EntityId object, const char* name) {
  const std::vector<const Descriptor*> h = state.History(object, name);
  for (auto it = h.rbegin(); it != h.rend(); ++it) {
    if ((*it)->provenance.sensor == "vision") return *it;
  }
  return nullptr;
}

// Every live descriptor of `entity` and of what lies below it.
void LiveBelow(const State& state, EntityId entity, std::vector<const Descriptor*>* out) {
  for (const Descriptor* d : state.Descriptors(entity)) out->push_back(d);
  for (EntityId child : state.Children(entity)) LiveBelow(state, child, out);
}

std::string Mm(double m) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", 1000 * m);
  return text;
}

class CheckPoseSource final : public KnowledgeSource {
 public:
  const Spec& spec() const override { return spec_; }

  // Objects whose pose is in doubt, seen by the camera before.
  std::vector<EntityId> Targets(const State& state) const override {
    std::vector<EntityId> out;
    for (EntityId o : state.EntitiesOfKind(EntityKind::kObject)) {
      const Descriptor* doubt = state.Current(o, "object.pose_doubt");
      if (doubt != nullptr && doubt->status == DescriptorStatus::kHypothesized &&
          LastSeen(state, o, "object.position") != nullptr &&
          LastSeen(state, o, "object.bbox") != nullptr) {
        out.push_back(o);
      }
    }
    return out;
  }

  std::string Why(const State& state, EntityId object) const override {
    const Descriptor* doubt = state.Current(object, "object.pose_doubt");
    if (doubt == nullptr) return {};
    const nlohmann::json j =
        nlohmann::json::parse(std::get<JsonText>(doubt->value).text, nullptr, false);
    if (!j.is_object()) return {};
    return "its pose is in doubt: " + j.value("detected", std::string("?")) + ", after contact " +
           j.value("contacts", nlohmann::json::array()).dump();
  }

  void Run(EntityId object, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    const Descriptor* doubt = state.Current(object, "object.pose_doubt");
    const Descriptor* was = LastSeen(state, object, "object.position");
    const Descriptor* was_box = LastSeen(state, object, "object.bbox");
    const Entity* workspace = state.AncestorOfKind(object, EntityKind::kWorkspace);
    if (doubt == nullptr || was == nullptr || was_box == nullptr || workspace == nullptr) {
      return batch->Fail(FailureKind::kTargetGone,
                         "target vanished: the object's doubt or its last look is gone");
    }
    std::optional<Localization> found = Look(state, workspace->id, devices, batch);
    if (!found) return;
    std::vector<Vec3> others;
    for (EntityId o : state.EntitiesOfKind(EntityKind::kObject)) {
      if (o == object || state.Current(o, "object.position") == nullptr) continue;
      if (const Descriptor* p = LastSeen(state, o, "object.position"))
        others.push_back(std::get<Vec3>(p->value));
    }
    const Vec3 old_position = std::get<Vec3>(was->value);
    const int r = MatchRegion(found->regions, old_position,
                              std::get<geometry::Box3>(was_box->value), others, kSearchM);
    if (r < 0) {
      return batch->Fail(FailureKind::kNoResult, "the camera sees no object of its shape within " +
                                                     Mm(kSearchM) + " mm of where it was");
    }
    const Region& now = found->regions[r];
    const Vec3 shift = now.position - old_position;
    const nlohmann::json detected =
        nlohmann::json::parse(std::get<JsonText>(doubt->value).text, nullptr, false);
    nlohmann::json check = {{"shift_m", {shift.x(), shift.y()}},
                            {"doubt", detected.is_object() ? detected : nlohmann::json()}};
    const std::string by = Mm(shift.head<2>().norm()) + " mm";
    if (shift.head<2>().norm() <= kMovedM) {
      check["moved"] = false;
      batch->PostDescriptor(object, "object.pose_check", JsonText{check.dump()},
                            PostOptions::WithStatus(DescriptorStatus::kVerified));
      batch->ChangeStatus(doubt->id, DescriptorStatus::kRejected,
                          "the camera sees it where it was (" + by + " off)");
      return;
    }
    // It moved: the object at its new pose is a new entity, explored afresh; what was measured
    // on it where it was is superseded. What does not depend on its pose stays with it.
    EntityRef moved =
        batch->NewEntity(EntityKind::kObject, workspace->id, state.entity(object)->label);
    PostOptions seen;
    seen.uncertainty.covariance = kSeenCovariance;
    batch->PostDescriptor(moved, "object.position", now.position, seen);
    batch->PostDescriptor(moved, "object.bbox", now.bbox);
    // (Not what a contact since its pose was last confirmed measured: one of them moved it, and
    // a press that pushes the object reads no stiffness of it.)
    std::vector<ActionId> suspect;
    if (detected.is_object() && detected.contains("contacts") && detected["contacts"].is_array()) {
      for (const nlohmann::json& a : detected["contacts"]) {
        if (a.is_number_integer()) suspect.push_back(a.get<ActionId>());
      }
    }
    for (const char* kept : {"object.compliance", "object.surface_type"}) {
      const Descriptor* d = state.Current(object, kept);
      if (d != nullptr &&
          std::find(suspect.begin(), suspect.end(), d->provenance.action) == suspect.end()) {
        PostOptions same = PostOptions::WithStatus(d->status);
        same.uncertainty = d->uncertainty;
        batch->PostDescriptor(moved, kept, d->value, same);
      }
    }
    std::vector<const Descriptor*> old;
    LiveBelow(state, object, &old);
    const std::string why = "the object moved " + by + " (" + Mm(shift.x()) + ", " + Mm(shift.y()) +
                            " mm): explored again as a new entity";
    for (const Descriptor* d : old) batch->ChangeStatus(d->id, DescriptorStatus::kSuperseded, why);
    check["moved"] = true;
    check["from"] = object;
    check["superseded"] = old.size();
    batch->PostDescriptor(moved, "object.pose_check", JsonText{check.dump()},
                          PostOptions::WithStatus(DescriptorStatus::kVerified));
  }

 private:
  // Farther than this from where it was, the camera's centroid says it moved (two images of a
  // still object agree within a fraction of it: tests/knowledge_sources/vision).
  static constexpr double kMovedM = 0.002;
  // Where to look for it.
  static constexpr double kSearchM = 0.04;
  Spec spec_{"vision.check_pose", "vision", {"object.pose_doubt"}, {"object.pose_check"}};
};

}  // namespace

void AddVisionSources(KnowledgeSourceList* list) {
  list->push_back(std::make_unique<LocalizeObjectsSource>());
  list->push_back(std::make_unique<CheckPoseSource>());
}

}  // namespace aex::knowledge_sources::vision
