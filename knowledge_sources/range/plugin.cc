// The range plugin: mechanisms of the point laser range sensor (section 4.2). For now
// range.centroid_height: a point measurement straight down at an object's 2-D centroid gives
// the height of its top there, which makes the vision position 3-D (d3), as in the
// reference's experiment 1 trace (the PLR centroid's z is the top at the centroid).
#include "knowledge_sources/knowledge_source.h"

namespace aex::knowledge_sources::range {

namespace {

using namespace aex::blackboard;
using geometry::Pose;
using geometry::Vec3;

class CentroidHeightSource final : public KnowledgeSource {
 public:
  CentroidHeightSource()
      : spec_{"range.centroid_height", "range", {"object.position"}, {"object.position"}} {}

  const Spec& spec() const override { return spec_; }

  // Objects whose position has no measured height yet (it came from a sensor without one).
  std::vector<EntityId> Targets(const State& state) const override {
    std::vector<EntityId> out;
    for (EntityId o : state.EntitiesOfKind(EntityKind::kObject)) {
      const Descriptor* p = state.Current(o, "object.position");
      if (p != nullptr && p->provenance.sensor == "vision") out.push_back(o);
    }
    return out;
  }

  void Run(EntityId object, const State& state, const Devices& devices, ActionBatch* batch) override {
    if (devices.range == nullptr || devices.arm == nullptr) return batch->Fail("sensor failed: no laser in this cell");
    const Descriptor* seen = state.Current(object, "object.position");
    if (seen == nullptr) return batch->Fail("target vanished: the object has no position any more");
    const Vec3 at = std::get<Vec3>(seen->value);
    double table = at.z();
    if (const Entity* ws = state.AncestorOfKind(object, EntityKind::kWorkspace)) {
      if (const Descriptor* b = state.Current(ws->id, "workspace.bounds")) {
        table = std::get<geometry::Box3>(b->value).min().z();
      }
    }
    Result<Pose> mount = devices.arm->Mount("range");
    if (!mount.ok()) return batch->Fail("sensor failed: " + mount.status().message());
    // The window 120 mm above the table, beam straight down: the 60-140 mm range then covers
    // the table and anything up to 60 mm tall.
    const Pose down = Pose::FromRpy(Vec3::Zero(), M_PI, 0, 0);
    const Pose flange(down.rotation(), Vec3(at.x(), at.y(), table + 0.12) - down.Rotate(mount->translation()));
    const double before = devices.arm->RobotTimeS();
    Result<drivers::RangeReading> r = devices.range->Point(flange);
    batch->set_robot_time_s(devices.arm->RobotTimeS() - before);
    if (!r.ok()) {
      return batch->Fail((r.status().code() == StatusCode::kFailedPrecondition ? "unreachable: " : "sensor failed: ") +
                         r.status().message());
    }
    Observation o;
    o.info.kind = "range_point";
    o.info.encoding = "json";
    o.info.sensor_pose = r->base_T_sensor;
    o.info.meta_json = r->valid ? "{\"valid\": true}" : "{\"valid\": false}";
    const std::string body = "{\"range_m\": " + std::to_string(r->range_m) + ", \"reason\": \"" + r->invalid_reason + "\"}";
    o.data.assign(body.begin(), body.end());
    batch->AddObservation(std::move(o));
    if (!r->valid) return batch->Fail("no return: " + r->invalid_reason);
    PostOptions p = PostOptions::Superseding(seen->id);
    // x and y as vision saw them; z the top measured at that point.
    p.uncertainty.covariance = {2.5e-5, 0, 0, 0, 2.5e-5, 0, 0, 0, 1e-7};
    batch->PostDescriptor(object, "object.position", Vec3(at.x(), at.y(), r->point.z()), p);
  }

 private:
  Spec spec_;
};

void Fill(KnowledgeSourceList* list) { list->push_back(std::make_unique<CentroidHeightSource>()); }

}  // namespace

}  // namespace aex::knowledge_sources::range

AEX_DEFINE_PLUGIN(aex::knowledge_sources::range::Fill)
