#include "knowledge_sources/vision/sources.h"

#include <nlohmann/json.hpp>

#include "knowledge_sources/common/post_objects.h"
#include "knowledge_sources/common/retry.h"
#include "knowledge_sources/knowledge_source.h"
#include "knowledge_sources/vision/localize.h"

namespace aex::knowledge_sources::vision {

namespace {

using namespace aex::blackboard;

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
    if (devices.camera == nullptr)
      return batch->Fail(FailureKind::kSensorFault, "sensor failed: no camera in this cell");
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
    if (!frame.ok())
      return batch->Fail(FailureKind::kSensorFault, "sensor failed: " + frame.status().message());
    batch->set_robot_time_s(0.1);
    batch->AddObservation(GreyObservation(frame->image, "image", frame->base_T_camera));
    Result<Localization> found = LocalizeObjects(*frame, table_z, options);
    if (!found.ok()) return batch->Fail(FailureKind::kNoResult, found.status().message());
    batch->AddObservation(
        GreyObservation(found->thresholded, "thresholded_image", frame->base_T_camera));
    std::vector<FoundEntity> found_objects;
    for (const Region& r : found->regions) found_objects.push_back({r.position, r.bbox});
    // Seen from above: a few millimetres in x and y; the height is not known yet.
    PostFoundObjects(workspace, found_objects, {2.5e-5, 0, 0, 0, 2.5e-5, 0, 0, 0, 1e-2}, 0.9,
                     batch);
  }

 private:
  Spec spec_;
};

}  // namespace

void AddVisionSources(KnowledgeSourceList* list) {
  list->push_back(std::make_unique<LocalizeObjectsSource>());
}

}  // namespace aex::knowledge_sources::vision
