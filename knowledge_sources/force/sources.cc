#include "knowledge_sources/force/sources.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "knowledge_sources/common/post_objects.h"
#include "knowledge_sources/common/retry.h"
#include "knowledge_sources/force/calibration.h"
#include "knowledge_sources/force/probe.h"

namespace aex::knowledge_sources::force {

namespace {

using namespace aex::blackboard;
using geometry::Box3;
using geometry::Plane;
using geometry::Pose;
using geometry::Vec3;

// Objects lower than this are thin: nothing to press or to probe on top of them.
constexpr double kThinM = 0.006;
// The tool starts this far above the top, or this far above the table when the top's height is
// not known.
constexpr double kApproachM = 0.02, kUnknownTopM = 0.1;
// The light force that marks first contact, and the firm one the compliance press goes to.
constexpr double kTouchN = 0.5, kPressN = 8.0;

// Objects with a position and a box that is not a thin one's: taller than thin, or of a height
// not known yet (a camera's box is flat; the touch finds the top).
std::vector<EntityId> SolidObjects(const State& state) {
  std::vector<EntityId> out;
  for (EntityId o : state.EntitiesOfKind(EntityKind::kObject)) {
    const Descriptor* b = state.Current(o, "object.bbox");
    if (state.Current(o, "object.position") == nullptr || b == nullptr) continue;
    const double h = std::get<Box3>(b->value).Size().z();
    if (h > 0 && h < kThinM) continue;
    out.push_back(o);
  }
  return out;
}

// Where the tool starts above the object: over its top when the box has a height, else high
// enough for anything the cell holds.
double StartZ(const Box3& box, double table_z) {
  return box.Size().z() > 0 ? box.max().z() + kApproachM : table_z + kUnknownTopM;
}

// --- force.compliance ----------------------------------------------------------------------

class ComplianceSource final : public KnowledgeSource {
 public:
  const Spec& spec() const override { return spec_; }

  std::vector<EntityId> Targets(const State& state) const override {
    std::vector<EntityId> out;
    for (EntityId o : SolidObjects(state)) {
      if (state.Current(o, "object.compliance") == nullptr) out.push_back(o);
    }
    return out;
  }

  void Run(EntityId object, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    Probe probe;
    Vec3 at;
    Box3 box;
    if (!OpenProbe(devices, batch, &probe) || !ReadObject(state, object, batch, &at, &box)) return;
    const double table = TableZ(state, object), start = StartZ(box, table);
    Result<Touch> light = TouchDown(probe, Vec3(at.x(), at.y(), start), kTouchN, table);
    if (!light.ok()) {
      Lift(probe, start);  // a search that found nothing ends just over the table
      probe.SetTime(batch);
      return batch->Fail(FailureOf(light.status()));
    }
    // From the first contact, on down until the firm force, but not through to the table.
    const double room = std::max(0.0, light->point.z() - table - 0.001);
    Result<drivers::GuardedMotion> press =
        probe.arm->GuardedMove(-Vec3::UnitZ(), std::min(0.02, room), kPressN, 0);
    Result<drivers::Wrench> firm = press.ok() ? RetryOnTimeout([&] { return probe.sensor->Read(); })
                                              : Result<drivers::Wrench>(press.status());
    Lift(probe, start);
    probe.SetTime(batch);
    if (!firm.ok()) return batch->Fail(FailureOf(firm.status()));
    if (!press->contact) {
      return batch->Fail(FailureKind::kNoReading, "no firm contact: the object gave way " +
                                                      std::to_string(press->travelled_m * 1000) +
                                                      " mm without carrying " +
                                                      std::to_string(kPressN) + " N");
    }
    const double depth = light->point.z() - press->reached.translation().z();
    const double gained = firm->force_n.norm() - light->force.norm();
    // A rigid object does not yield measurably: the guarded move's step (0.2 mm) bounds the
    // depth, and the stiffness is stated as what that bound allows.
    const double step = 0.0002;
    const bool rigid = depth <= 1.5 * step;
    const double k = gained / std::max(depth, step);
    batch->AddObservation(Readings("force_press", {{"touch", Json(light->point)},
                                                   {"touch_force", Json(light->force)},
                                                   {"press", Json(press->reached.translation())},
                                                   {"press_force", Json(firm->force_n)},
                                                   {"depth_m", depth},
                                                   {"rigid", rigid}}));
    PostOptions p;
    // The wrist's scale is not calibrated (a few per cent); the depth is known to a step.
    const double sigma = rigid ? k : std::hypot(0.05 * k, k * step / std::max(depth, step));
    p.uncertainty.covariance = {sigma * sigma};
    batch->PostDescriptor(object, "object.compliance", k, p);
  }

 private:
  Spec spec_{
      "force.compliance", "force", {"object.position", "object.bbox"}, {"object.compliance"}};
};

// --- force.surface_normal ------------------------------------------------------------------

// The normal's error from four touches `d` apart on a face sloped `slope_rad`: each touch's
// height is known to the guarded move's step (0.2 mm, uniform) and, on a slope, the arm's
// repeatability across it (0.2 mm) turns into height too.
double TouchSigma(double d, double slope_rad) {
  const double point = std::hypot(0.0002 / std::sqrt(12.0), 0.0002 * std::tan(slope_rad));
  return std::max(0.001, std::sqrt(2.0) * point / d);
}

// Two independent estimates' errors, weighted together.
double Fused(double a, double b) { return 1 / std::sqrt(1 / (a * a) + 1 / (b * b)); }

class SurfaceNormalSource final : public KnowledgeSource {
 public:
  const Spec& spec() const override { return spec_; }

  // Objects no mechanism has found a surface of (with the laser there, its coarse scans come
  // first and find the top cheaper).
  std::vector<EntityId> Targets(const State& state) const override {
    std::vector<EntityId> out;
    for (EntityId o : SolidObjects(state)) {
      if (state.Children(o, EntityKind::kSurface).empty()) out.push_back(o);
    }
    return out;
  }

  // The normal's error: from the touches of a 15 mm square, and with the wrist calibrated from
  // the force of four pushes as well.
  std::optional<ExpectedError> Expected(const State& state,
                                        const std::string& descriptor) const override {
    if (descriptor != "surface.plane") return std::nullopt;
    const StoredCalibration c = ReadCalibration(state, NowS());
    if (c.state != StoredCalibration::State::kFresh) return ExpectedError{std::nullopt, c.why};
    return ExpectedError{Fused(TouchSigma(0.015, 0), ForceNormalSigma(c.calibration, 4)), c.why};
  }

  void Run(EntityId object, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    Probe probe;
    Vec3 at;
    Box3 box;
    if (!OpenProbe(devices, batch, &probe) || !ReadObject(state, object, batch, &at, &box)) return;
    const double table = TableZ(state, object), start = StartZ(box, table);
    // A square about the position, a quarter of the box's smaller side across (at most 15 mm),
    // counter-clockwise seen from above so that Newell's normal points up. A corner that finds
    // nothing (the position is off the middle: a camera's, of a tall object) halves the square,
    // twice at most.
    double d = std::min(0.015, box.Size().head<2>().minCoeff() / 4);
    std::vector<Touch> touches;
    for (int attempt = 0; attempt < 3 && touches.size() < 4; ++attempt, d *= 0.5) {
      touches.clear();
      const Vec3 c(at.x() - d / 2, at.y() - d / 2, start);
      for (const Vec3& offset : {Vec3(0, 0, 0), Vec3(d, 0, 0), Vec3(d, d, 0), Vec3(0, d, 0)}) {
        Result<Touch> t = TouchDown(probe, c + offset, kTouchN, table);
        Lift(probe, start);
        if (!t.ok() && (t.status().code() != StatusCode::kNotFound || attempt == 2)) {
          probe.SetTime(batch);
          return batch->Fail(FailureOf(t.status()));
        }
        if (!t.ok()) break;
        touches.push_back(*t);
      }
    }
    d *= 2;  // the square that was touched
    probe.SetTime(batch);
    std::vector<Vec3> points;
    for (const Touch& t : touches) points.push_back(t.point);
    Result<Plane> plane = Plane::FromPoints(points);
    if (!plane.ok())
      return batch->Fail(FailureKind::kNoResult, "no plane: " + plane.status().message());
    // The four touches must lie on one plane: one that reached past an edge onto a lower face
    // (or the table) would not.
    double worst = 0;
    for (const Vec3& p : points) worst = std::max(worst, std::abs(plane->SignedDistance(p)));
    if (worst > 0.001) {
      return batch->Fail(
          FailureKind::kNoResult,
          "no plane: the four touches are not on one face (" + std::to_string(worst * 1000) +
              " mm off); the object is smaller than the square or its top is not flat");
    }
    nlohmann::json meta{{"square_m", d}, {"touches", nlohmann::json::array()}};
    for (const Touch& t : touches)
      meta["touches"].push_back({{"point", Json(t.point)}, {"force", Json(t.force)}});
    meta["position_normal"] = Json(plane->normal());
    double sigma_n = TouchSigma(d, std::acos(std::clamp(std::abs(plane->normal().z()), 0.0, 1.0)));
    Vec3 normal = plane->normal();
    // With the wrist calibrated: four pushes at the square's middle about the touched normal,
    // from four sides; the corrected force normal and the touched one, each weighted by its
    // expected error.
    const StoredCalibration c = ReadCalibration(state, NowS());
    meta["calibration"] = c.why;
    if (c.state == StoredCalibration::State::kFresh) {
      Vec3 middle = Vec3::Zero();
      for (const Vec3& x : points) middle += x / 4.0;
      const double tilt = 30 * M_PI / 180;
      nlohmann::json log = nlohmann::json::array();
      const std::vector<ForceSample> pushes = PushesOnFace(
          probe, *plane, middle, normal,
          {{tilt, 0, 0}, {tilt, M_PI / 2, M_PI / 2}, {tilt, M_PI, 0}, {tilt, -M_PI / 2, M_PI / 2}},
          4, start, kPushN, &log);
      probe.SetTime(batch);
      meta["pushes"] = log;
      if (std::optional<Vec3> f = ForceNormal(pushes, c.calibration)) {
        const double sigma_f = ForceNormalSigma(c.calibration, static_cast<int>(pushes.size()));
        meta["force_normal"] = Json(*f);
        normal = (normal / (sigma_n * sigma_n) + *f / (sigma_f * sigma_f)).normalized();
        sigma_n = Fused(sigma_n, sigma_f);
        plane = Plane::FromPointNormal(middle, normal);
      }
    }
    batch->AddObservation(Readings("force_touches", meta));
    EntityRef s = batch->NewEntity(EntityKind::kSurface, object, "top");
    PostOptions p = PostOptions::WithStatus(DescriptorStatus::kHypothesized);
    p.uncertainty.covariance = {sigma_n * sigma_n, 0, 0, 0.0003 * 0.0003};
    batch->PostDescriptor(s, "surface.plane", *plane, p);
    batch->PostDescriptor(s, "surface.points", points);
  }

 private:
  Spec spec_{"force.surface_normal",
             "force",
             {"object.position", "object.bbox"},
             {"surface.plane", "surface.points"}};
};

}  // namespace

void AddForceSources(KnowledgeSourceList* list) {
  list->push_back(std::make_unique<ComplianceSource>());
  list->push_back(std::make_unique<SurfaceNormalSource>());
  list->push_back(MakeCalibrationSource());
}

}  // namespace aex::knowledge_sources::force
