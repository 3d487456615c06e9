#include "knowledge_sources/force/sources.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "knowledge_sources/common/flange.h"
#include "knowledge_sources/common/observation.h"
#include "knowledge_sources/common/post_objects.h"
#include "knowledge_sources/common/retry.h"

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

// The wrist sensor and the arm (the tool tip is the probe).
using Probe = Mounted<drivers::ForceTorqueSensor>;

bool OpenProbe(const Devices& devices, ActionBatch* batch, Probe* probe) {
  return OpenMounted(devices.force, devices.arm, "force", "wrist force sensor", batch, probe);
}

// The tool pointing straight down with its tip at `tip`.
Pose Down(const Vec3& tip) { return Pose::FromRpy(tip, M_PI, 0, 0); }

struct Touch {
  Vec3 point;                 // the tool tip where the force passed the limit
  Vec3 force = Vec3::Zero();  // what the wrist read there (its own frame, its own scale)
};

// From above `at`, down until the force passes `limit_n`, but not onto the table (1 mm above
// `table_z`): contact there is no contact with the object. The wrist is read at the stop.
Result<Touch> TouchDown(const Probe& probe, const Vec3& at, double limit_n, double table_z) {
  Result<drivers::Motion> over = probe.arm->MoveTo(Down(at), 0);
  if (!over.ok()) return over.status();
  const double search_m = over->reached.translation().z() - (table_z + 0.001);
  Result<drivers::GuardedMotion> g = probe.arm->GuardedMove(-Vec3::UnitZ(), search_m, limit_n, 0);
  if (!g.ok()) return g.status();
  if (!g->contact) {
    char where[64];
    std::snprintf(where, sizeof where, " at (%.4f, %.4f)", at.x(), at.y());
    return NotFound("no contact: nothing under the tool above the table" + std::string(where));
  }
  Result<drivers::Wrench> w = RetryOnTimeout([&] { return probe.sensor->Read(); });
  if (!w.ok()) return w.status();
  return Touch{g->reached.translation(), w->force_n};
}

nlohmann::json Json(const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

// An observation of the wrist's readings, the numbers in its meta JSON (and as its data).
Observation Readings(const std::string& kind, const nlohmann::json& meta) {
  const std::string text = meta.dump();
  return JsonObservation(kind, "force", text, text);
}

// Lifts the tool straight up to `clear_z`, out of the contact (a guarded move: a planned
// motion would count the touched surface as a collision). Best effort: the outcome of the
// action does not depend on it, and the next action's first motion fails if it did not work.
void Lift(const Probe& probe, double clear_z) {
  const double up = clear_z - probe.arm->CurrentPose().translation().z();
  if (up > 0) (void)probe.arm->GuardedMove(Vec3::UnitZ(), up, 1e6, 0);
}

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

bool ReadObject(const State& state, EntityId object, ActionBatch* batch, Vec3* position,
                Box3* box) {
  const Descriptor* p = state.Current(object, "object.position");
  const Descriptor* b = state.Current(object, "object.bbox");
  if (p == nullptr || b == nullptr) {
    batch->Fail(FailureKind::kTargetGone,
                "target vanished: the object has no position or box any more");
    return false;
  }
  *position = std::get<Vec3>(p->value);
  *box = std::get<Box3>(b->value);
  return true;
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
    batch->AddObservation(Readings("force_touches", meta));
    EntityRef s = batch->NewEntity(EntityKind::kSurface, object, "top");
    PostOptions p = PostOptions::WithStatus(DescriptorStatus::kHypothesized);
    // Four touches d apart, each known to about 0.2 mm (the guarded move's step) and the arm's
    // repeatability.
    const double sigma_n = std::max(0.003, 0.0003 / d);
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
}

}  // namespace aex::knowledge_sources::force
