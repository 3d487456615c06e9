#include "knowledge_sources/force/calibration.h"

#include <algorithm>
#include <cmath>

#include "geometry/angles.h"
#include "knowledge_sources/common/post_objects.h"
#include "knowledge_sources/force/probe.h"

namespace aex::knowledge_sources::force {

namespace {

using namespace aex::blackboard;
using geometry::Box3;
using geometry::Plane;

constexpr int kTrainingFaces = 10, kTestFaces = 10;
constexpr double kTouchN = 0.5;
// A face's normal is known well enough to train on when it is verified or within this.
constexpr double kKnownRad = 0.5 * M_PI / 180;

struct KnownFace {
  EntityId object = 0, surface = 0;
  Plane plane;
  Vec3 spot = Vec3::Zero();  // where to push: the middle of the points measured on it
  double sigma_rad = 0;
  double clear_z = 0;  // above the object's box
  double table_z = 0;
};

// The faces of rigid objects whose normals the blackboard knows, best known first. Faces that
// look down (undercuts) are left out: the tool would have to point up.
std::vector<KnownFace> KnownFaces(const State& state) {
  std::vector<KnownFace> out;
  for (EntityId o : state.EntitiesOfKind(EntityKind::kObject)) {
    const Descriptor* box = state.Current(o, "object.bbox");
    const Descriptor* category = state.Current(o, "object.category");
    if (box == nullptr) continue;
    if (category != nullptr && std::get<std::string>(category->value) == "compliant") continue;
    const Box3 b = std::get<Box3>(box->value);
    for (EntityId s : state.Children(o, EntityKind::kSurface)) {
      const Descriptor* plane = state.Current(s, "surface.plane");
      const Descriptor* points = state.Current(s, "surface.points");
      if (plane == nullptr || points == nullptr) continue;
      const auto& cov = plane->uncertainty.covariance;
      const double sigma = cov.empty() ? INFINITY : std::sqrt(cov[0]);
      if (plane->status == DescriptorStatus::kRejected) continue;
      if (plane->status != DescriptorStatus::kVerified && !(sigma <= kKnownRad)) continue;
      const Plane p = std::get<Plane>(plane->value);
      const auto& pts = std::get<std::vector<Vec3>>(points->value);
      if (pts.size() < 3 || p.normal().z() < -0.05) continue;
      Vec3 mean = Vec3::Zero();
      for (const Vec3& x : pts) mean += x;
      KnownFace f;
      f.object = o;
      f.surface = s;
      f.plane = p;
      f.spot = p.Project(mean / static_cast<double>(pts.size()));
      f.sigma_rad =
          plane->status == DescriptorStatus::kVerified ? std::min(sigma, kKnownRad) : sigma;
      f.clear_z = b.max().z() + 0.03;
      f.table_z = TableZ(state, o);
      out.push_back(f);
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const KnownFace& a, const KnownFace& b) {
    return a.sigma_rad < b.sigma_rad;
  });
  return out;
}

// The normal from four touches straight down about the spot, a square `d` across,
// counter-clockwise from above (Newell's normal then points up).
std::optional<Vec3> TouchedNormal(const Probe& probe, const KnownFace& face, double d) {
  std::vector<Vec3> points;
  for (const Vec3& offset : {Vec3(-d, -d, 0), Vec3(d, -d, 0), Vec3(d, d, 0), Vec3(-d, d, 0)}) {
    const Vec3 at = face.spot + 0.5 * offset;
    Result<Touch> t = TouchDown(probe, Vec3(at.x(), at.y(), face.clear_z), kTouchN, face.table_z);
    Lift(probe, face.clear_z);
    if (!t.ok() || std::abs(face.plane.SignedDistance(t->point)) > 0.002) return std::nullopt;
    points.push_back(t->point);
  }
  Result<Plane> p = Plane::FromPoints(points);
  if (!p.ok()) return std::nullopt;
  return p->normal();
}

class CalibrationSource final : public KnowledgeSource {
 public:
  const Spec& spec() const override { return spec_; }

  // The workspace, when no calibration in date is on the blackboard and it knows enough faces.
  std::vector<EntityId> Targets(const State& state) const override {
    if (ReadCalibration(state, NowS()).state == StoredCalibration::State::kFresh) return {};
    if (static_cast<int>(KnownFaces(state).size()) < kTrainingFaces) return {};
    return state.EntitiesOfKind(EntityKind::kWorkspace);
  }

  void Run(EntityId workspace, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    Probe probe;
    if (!OpenProbe(devices, batch, &probe)) return;
    const std::vector<KnownFace> faces = KnownFaces(state);
    // Tilts outside the friction cone, on several sides, the tool rolled a quarter turn on
    // every other push, so that the reaction's part along the face falls on x and on y.
    const std::vector<Vec3> training_sets = {
        {geometry::Radians(25), 0, 0},        {geometry::Radians(40), M_PI, M_PI / 2},
        {geometry::Radians(32), M_PI / 2, 0}, {geometry::Radians(36), -M_PI / 2, M_PI / 2},
        {geometry::Radians(28), M_PI, 0},     {geometry::Radians(44), 0, M_PI / 2}};
    std::vector<ForceSample> samples;
    nlohmann::json training = nlohmann::json::array();
    size_t next = 0;
    int trained = 0;
    for (; next < faces.size() && trained < kTrainingFaces; ++next) {
      nlohmann::json log = nlohmann::json::array();
      std::vector<ForceSample> s =
          PushesOnFace(probe, faces[next].plane, faces[next].spot, faces[next].plane.normal(),
                       training_sets, 3, faces[next].clear_z, kPushN, &log);
      training.push_back({{"surface", faces[next].surface},
                          {"object", faces[next].object},
                          {"normal", Json(faces[next].plane.normal())},
                          {"pushes", log}});
      if (s.empty()) continue;
      ++trained;
      samples.insert(samples.end(), s.begin(), s.end());
    }
    if (trained < kTrainingFaces) {
      probe.SetTime(batch);
      return batch->Fail(FailureKind::kNoResult,
                         "no calibration: " + std::to_string(trained) + " of the " +
                             std::to_string(faces.size()) +
                             " faces of known normal took a push; the calibration needs " +
                             std::to_string(kTrainingFaces));
    }
    Result<ForceCalibration> c = Calibrate(samples, kTrainingFaces);
    if (!c.ok()) {
      probe.SetTime(batch);
      return batch->Fail(FailureKind::kNoResult, "no calibration: " + c.status().message());
    }
    // The reference's test (Table 4.3): further faces, each from touched points and from the
    // corrected force of pushes about that normal, from four sides.
    const std::vector<Vec3> test_sets = {{geometry::Radians(30), 0, 0},
                                         {geometry::Radians(30), M_PI / 2, M_PI / 2},
                                         {geometry::Radians(30), M_PI, 0},
                                         {geometry::Radians(30), -M_PI / 2, M_PI / 2}};
    nlohmann::json tests = nlohmann::json::array();
    for (int tested = 0; next < faces.size() && tested < kTestFaces; ++next) {
      const KnownFace& f = faces[next];
      std::optional<Vec3> touched = TouchedNormal(probe, f, 0.008);
      if (!touched) continue;
      nlohmann::json log = nlohmann::json::array();
      std::vector<ForceSample> s =
          PushesOnFace(probe, f.plane, f.spot, *touched, test_sets, 4, f.clear_z, kPushN, &log);
      std::optional<Vec3> from_force = ForceNormal(s, *c);
      if (!from_force) continue;
      ++tested;
      tests.push_back(
          {{"surface", f.surface},
           {"object", f.object},
           {"known", Json(f.plane.normal())},
           {"position", Json(*touched)},
           {"force", Json(*from_force)},
           {"position_deg", geometry::Degrees(AngleBetween(*touched, f.plane.normal()))},
           {"force_deg", geometry::Degrees(AngleBetween(*from_force, f.plane.normal()))},
           {"pushes", s.size()}});
    }
    probe.SetTime(batch);
    nlohmann::json j = CalibrationJson(*c);
    j["date"] = IsoDate(NowS());
    j["training"] = training;
    j["test"] = tests;
    batch->AddObservation(Readings("force_calibration", j));
    PostOptions p = PostOptions::WithStatus(DescriptorStatus::kVerified);
    if (const Descriptor* old = state.Current(workspace, "workspace.force_calibration"))
      p.supersedes = old->id;
    p.uncertainty.covariance = {c->residual_rad * c->residual_rad};
    batch->PostDescriptor(workspace, "workspace.force_calibration", JsonText{j.dump()}, p);
  }

 private:
  Spec spec_{"force.calibration",
             "force",
             {"surface.plane", "surface.points"},
             {"workspace.force_calibration"}};
};

}  // namespace

std::unique_ptr<KnowledgeSource> MakeCalibrationSource() {
  return std::make_unique<CalibrationSource>();
}

}  // namespace aex::knowledge_sources::force
