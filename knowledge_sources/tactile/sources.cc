#include "knowledge_sources/tactile/sources.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>

#include "base/base64.h"
#include "geometry/angles.h"
#include "knowledge_sources/common/flange.h"
#include "knowledge_sources/common/observation.h"
#include "knowledge_sources/common/png.h"
#include "knowledge_sources/common/post_objects.h"
#include "knowledge_sources/common/retry.h"
#include "knowledge_sources/tactile/composite.h"
#include "knowledge_sources/tactile/edges.h"
#include "knowledge_sources/tactile/imprint_type.h"
#include "knowledge_sources/tactile/tracking.h"
#include "modeler/render.h"

namespace aex::knowledge_sources::tactile {

namespace {

using namespace aex::blackboard;
using geometry::Box3;
using geometry::Pose;
using geometry::Vec2;
using geometry::Vec3;

constexpr double kThinM = 0.006;
// The pad starts this far over the object's top.
constexpr double kWindowM = 0.006;
constexpr double kPressN = 8.0, kMaxPressN = 40.0;
constexpr int kMaxPresses = 64;

// A press that reads everything flat under the pad. A pad tilted a fraction of a degree (its
// calibration) touches with one side first, and a light press leaves the far side unread; so a
// light press (kPressN) is followed by one as firm as takes the taxels in contact in by about
// 0.9 mm (1.5 x full scale; the tilt over the pad is ~0.6 mm), allowing for half as many again
// coming into contact — but never further than `max_squeeze_m` (a thin object's thickness less
// 0.5 mm keeps the table under it untouched). The light press tells the pad's stiffness: its
// force over its summed readings is the force per taxel at full scale. A light press that first
// touched farther than `farthest_m` from the pad met something other than what it is after (the
// table beside a thin object, a face below the traced one) and is not repeated. The imprint
// returned is Normalized.
struct FlatPress {
  drivers::TactileImprint imprint;  // Normalized
  drivers::TactileImprint raw;      // as read
  double first_contact_m = -1;      // of the light press
  double pitch_m = 0;
};
Result<FlatPress> PressFlat(drivers::TactilePad& pad, const Pose& flange, double room_m,
                            double max_n, double farthest_m) {
  Result<drivers::TactileImprint> light =
      RetryOnTimeout([&] { return pad.Press(flange, kPressN); });
  if (!light.ok()) return light.status();
  FlatPress out{Normalized(*light), *light, light->first_contact_m, light->pitch_m};
  if (light->first_contact_m < 0 || light->first_contact_m > farthest_m)
    return out;    // not on what it is after
  double sum = 0;  // every reading: every taxel that touched carries some of the force
  int n = 0;
  for (size_t i = 0; i < light->pressure.size(); ++i) {
    sum += light->pressure[i];
    n += out.imprint.pressure[i] > kContact;
  }
  const double squeeze = std::min(1.5 * light->full_scale_m, room_m - 0.0005);
  if (n == 0 || sum <= 0 || light->full_scale_m <= 0 || squeeze <= light->full_scale_m) return out;
  const double firm_n =
      std::min(max_n, light->force_n / sum * (squeeze / light->full_scale_m) * 1.5 * n);
  if (firm_n <= light->force_n) return out;
  Result<drivers::TactileImprint> firm = RetryOnTimeout([&] { return pad.Press(flange, firm_n); });
  if (!firm.ok()) return firm.status();
  out.imprint = Normalized(*firm);
  out.raw = *firm;
  return out;
}

// The pad and the arm, with the calibrated mount.
using Pad = Mounted<drivers::TactilePad>;

bool OpenPad(const Devices& devices, ActionBatch* batch, Pad* pad) {
  return OpenMounted(devices.tactile, devices.arm, "tactile", "tactile pad", batch, pad);
}

bool Thin(const State& state, EntityId object) {
  const Descriptor* b = state.Current(object, "object.bbox");
  const double h = b != nullptr ? std::get<Box3>(b->value).Size().z() : 0;
  if (h > 0 && h < kThinM) return true;
  const Descriptor* c = state.Current(object, "object.category");
  return c != nullptr && std::get<std::string>(c->value) == "thin";
}

class CompositeImprintSource final : public KnowledgeSource {
 public:
  const Spec& spec() const override { return spec_; }

  std::vector<EntityId> Targets(const State& state) const override {
    std::vector<EntityId> out;
    for (EntityId o : state.EntitiesOfKind(EntityKind::kObject)) {
      if (state.Current(o, "object.position") == nullptr ||
          state.Current(o, "object.bbox") == nullptr)
        continue;
      if (state.Current(o, "object.imprint") == nullptr && Thin(state, o)) out.push_back(o);
    }
    return out;
  }

  void Run(EntityId object, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    Pad pad;
    if (!OpenPad(devices, batch, &pad)) return;
    const auto set_time = [&] { pad.SetTime(batch); };
    const Pose* mount = &pad.mount;
    Vec3 at;
    Box3 box;
    if (!ReadObject(state, object, batch, &at, &box)) return;
    const double table = TableZ(state, object);
    // The top: the box's, or for a flat box (a camera's) the highest point measured on the
    // object, or at worst as high as a thin object can be.
    double top = box.max().z();
    if (box.Size().z() <= 0) {
      top = table;
      for (EntityId e : state.Children(object, EntityKind::kSurface)) {
        if (const Descriptor* d = state.Current(e, "surface.points")) {
          for (const Vec3& q : std::get<std::vector<Vec3>>(d->value)) top = std::max(top, q.z());
        }
      }
      if (top <= table) top = table + kThinM;
    }
    // The composite's grid covers the box and a pad's half-length around it.
    const geometry::Box2 region =
        geometry::Box2(box.min().head<2>(), box.max().head<2>()).Inflated(0.03);
    std::optional<Composite> composite;
    // The places form a lattice half a pad apart along the pad's axes (50 % overlap: 8 columns
    // along its x, 5 rows along its y), from the object's position; each is pressed once.
    const Eigen::Matrix3d pad_R = FlangeFor(Pose(), Vec3::Zero(), -Vec3::UnitZ()).rotation_matrix();
    const auto place = [&](int i, int j, double pitch) {
      return Vec2(at.head<2>() + (pad_R * Vec3(i * 8 * pitch, j * 5 * pitch, 0)).head<2>());
    };
    double pitch = 0;
    std::vector<std::pair<int, int>> stack = {{0, 0}};
    std::set<std::pair<int, int>> pressed;
    nlohmann::json presses = nlohmann::json::array();
    while (!stack.empty() && static_cast<int>(pressed.size()) < kMaxPresses) {
      const std::pair<int, int> ij = stack.back();
      stack.pop_back();
      if (!pressed.insert(ij).second) continue;
      const Vec2 centre = place(ij.first, ij.second, pitch);
      if (!region.Contains(centre)) continue;
      const Pose flange =
          FlangeFor(*mount, Vec3(centre.x(), centre.y(), top + kWindowM), -Vec3::UnitZ());
      // The object's top is kWindowM under the pad; a first contact half its thickness farther
      // is on the bare table beside it — then nothing of the object is under the pad.
      const double table_beyond_m = kWindowM + 0.5 * (top - table);
      Result<FlatPress> press =
          PressFlat(*pad.sensor, flange, top - table, kMaxPressN, table_beyond_m);
      if (!press.ok()) {
        set_time();
        return batch->Fail(FailureOf(press.status()));
      }
      const bool on_table = press->first_contact_m > table_beyond_m;
      const drivers::TactileImprint* imprint = &press->imprint;
      if (!composite) composite.emplace(region, press->pitch_m), pitch = press->pitch_m;
      int contact = 0;
      if (!on_table) {
        for (float v : imprint->pressure) contact += v > kContact;
      }
      presses.push_back({{"at", {centre.x(), centre.y()}}, {"contact_taxels", contact}});
      if (contact == 0) {
        if (composite->presses() == 0 && ij == std::make_pair(0, 0)) {
          set_time();
          return batch->Fail(FailureKind::kNoReading,
                             "no contact: the pad found nothing at the object's position");
        }
        continue;
      }
      const std::pair<int, int> shift =
          composite->presses() > 0 ? composite->BestShift(*imprint, 2) : std::make_pair(0, 0);
      presses.back()["shift_cells"] = {shift.first, shift.second};
      composite->Add(*imprint, shift);
      // Half a pad on, wherever the object runs off this imprint.
      for (int d : NextDirections(*imprint)) {
        const Vec2 dir = Direction(d);
        stack.push_back({ij.first + static_cast<int>(std::lround(dir.x())),
                         ij.second + static_cast<int>(std::lround(dir.y()))});
      }
    }
    set_time();
    if (!composite || composite->ContactCells().empty())
      return batch->Fail(FailureKind::kNoReading, "no contact: the pad found nothing");
    const ImprintShape shape = ShapeOf(*composite);
    nlohmann::json j;
    j["outline"] = nlohmann::json::array();
    for (const Vec2& v : shape.outline) j["outline"].push_back({v.x(), v.y()});
    j["area_m2"] = shape.area_m2;
    j["length_m"] = shape.length_m;
    j["width_m"] = shape.width_m;
    j["pitch_m"] = composite->pitch_m();
    j["origin"] = {composite->origin().x(), composite->origin().y()};
    j["rows"] = composite->rows();
    j["cols"] = composite->cols();
    j["presses"] = composite->presses();
    j["complete"] = stack.empty();  // false: the press limit stopped the exploration
    j["image_png_base64"] =
        EncodeBase64(EncodePngGrey(composite->Grey(), composite->cols(), composite->rows()));
    batch->AddObservation(JsonObservation("tactile_composite", "tactile",
                                          nlohmann::json{{"presses", presses}}.dump()));
    batch->PostDescriptor(object, "object.imprint", JsonText{j.dump()});
  }

 private:
  Spec spec_{"tactile.composite_imprint",
             "tactile",
             {"object.position", "object.bbox"},
             {"object.imprint"}};
};

// --- tactile.trace_edges -------------------------------------------------------------------

// The edges and vertices of a face turned up (section 4.3.3): from the face's middle the pad,
// pressed flat on it (its normal along the face's), moves in 8 mm steps until its imprint shows
// where the face ends; from that edge the pad tracks the face's edges around it (tracking.h:
// turned along each edge, re-centred when the edge drifts off it, vertices where the contact
// turns). A tracking that does not come round leaves its lines to the probes, which go on in
// each of sixteen directions: the lines seen of one side are merged (the straightest decides:
// a direction that runs into a corner sees two edges under the pad and fits worse), taken in
// order around the face, and consecutive ones meet at its vertices. Vertices and edges are
// posted verified. A compliant object gets no tracing (rules/scheduling.json).
class TraceEdgesSource final : public KnowledgeSource {
 public:
  const Spec& spec() const override { return spec_; }

  std::vector<EntityId> Targets(const State& state) const override {
    std::vector<EntityId> out;
    for (EntityId s : state.EntitiesOfKind(EntityKind::kSurface)) {
      const Descriptor* p = state.Current(s, "surface.plane");
      if (p == nullptr || state.Current(s, "surface.points") == nullptr) continue;
      if (std::get<geometry::Plane>(p->value).normal().z() < 0.7) continue;  // the pad presses down
      if (!state.Children(s, EntityKind::kEdge).empty()) continue;
      const Entity* o = state.AncestorOfKind(s, EntityKind::kObject);
      if (o == nullptr || Thin(state, o->id)) continue;
      out.push_back(s);
    }
    return out;
  }

  void Run(EntityId surface, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    Pad pad;
    if (!OpenPad(devices, batch, &pad)) return;
    const auto set_time = [&] { pad.SetTime(batch); };
    const Pose* mount = &pad.mount;
    const Descriptor* plane_d = state.Current(surface, "surface.plane");
    const Descriptor* points_d = state.Current(surface, "surface.points");
    if (plane_d == nullptr || points_d == nullptr)
      return batch->Fail(FailureKind::kTargetGone,
                         "target vanished: the surface has no plane any more");
    const geometry::Plane plane = std::get<geometry::Plane>(plane_d->value);
    Vec3 middle = Vec3::Zero();
    const auto& pts = std::get<std::vector<Vec3>>(points_d->value);
    for (const Vec3& q : pts) middle += q / static_cast<double>(pts.size());
    const FaceFrame face = FaceFrame::Of(plane, middle);
    // The pad flat on the face at `centre` (face frame), its long side along `along` or, by
    // default, as FlangeFor turns it; the readings as contact (over 0.4: on a rigid face pressed
    // firmly the taxels over it read clearly), none (under 0.1: cross-talk and noise beyond the
    // edge) or a little (between: the far side of a slightly tilted pad).
    int presses = 0, collisions = 0;
    const auto press_at = [&](const Vec2& centre,
                              const std::optional<Vec2>& along) -> Result<drivers::TactileImprint> {
      const Vec3 at = face.ToWorld(centre) + kWindowM * face.n;
      const Pose flange =
          along ? FlangeFor(*mount, at, -face.n, along->x() * face.u + along->y() * face.v)
                : FlangeFor(*mount, at, -face.n);
      Result<FlatPress> press = PressFlat(*pad.sensor, flange, 0.01, kMaxTraceN, kBelowFaceM);
      ++presses;
      if (!press.ok() && press.status().code() == StatusCode::kFailedPrecondition &&
          press.status().message().find("collision") != std::string::npos) {
        // The way there runs into the object (a wall beside a lower face): lifted clear along
        // the face's normal, the pad has nothing of this face under it there.
        const Pose now = pad.arm->CurrentPose();
        (void)pad.arm->MoveTo(Pose(now.rotation_matrix(), now.translation() + 0.03 * face.n), 0);
        drivers::TactileImprint none;
        none.pressure.assign(none.rows * none.cols, 0.0f);
        ++collisions;
        return none;
      }
      if (!press.ok()) return press.status();
      drivers::TactileImprint touched = press->raw;
      // Nothing at the face's height: nothing under the pad, only something well below the face
      // (past its edge), or something well above it that the pad rested on first (a taller
      // neighbour, a wall), whose outline is no edge of this face.
      const bool beyond = press->first_contact_m < 0 || press->first_contact_m > kBelowFaceM ||
                          press->first_contact_m < kWindowM - 0.002;
      for (float& v : touched.pressure) {
        v = beyond ? 0.0f : v > 0.4f ? 1.0f : (v < 0.1f ? 0.0f : 0.5f);
      }
      if (beyond) touched.first_contact_m = -1;
      return touched;
    };
    std::vector<EdgeLine> lines;
    nlohmann::json probes = nlohmann::json::array();
    std::optional<TrackedFace> tracked;
    const auto came_round = [&] {
      return tracked && tracked->closed && tracked->polygon.edges.size() >= 3;
    };
    for (int k = 0; k < kDirections; ++k) {
      const double a = 2 * M_PI * k / kDirections;
      const Vec2 d(std::cos(a), std::sin(a));
      nlohmann::json probe{{"direction_deg", 360.0 * k / kDirections}};
      for (double step = 0; step <= 0.040 + 1e-9; step += 0.008) {
        Result<drivers::TactileImprint> touched = press_at(step * d, std::nullopt);
        if (!touched.ok()) {
          set_time();
          return batch->Fail(FailureOf(touched.status()));
        }
        if (touched->first_contact_m < 0) {
          probe["found"] = "nothing at " + std::to_string(step * 1000) + " mm";
          break;
        }
        const std::optional<EdgeLine> e = EdgeInImprint(*touched, face);
        // An edge of this face lies ahead, the face's middle behind it.
        if (e && e->normal.dot(d) > 0.5 && e->offset > 0.002) {
          lines.push_back(*e);
          probe["found"] = "an edge at " + std::to_string(step * 1000) + " mm";
          probe["normal"] = {e->normal.x(), e->normal.y()};
          probe["offset_m"] = e->offset;
          if (!tracked) {
            // Track the face's edges from the first one seen (the reference's way); if that
            // does not come round, the probes go on in the other directions.
            const PressOnFace along_edge = [&](const Vec2& c,
                                               const Vec2& x) -> Result<BoundaryPoints> {
              Result<drivers::TactileImprint> t = press_at(c, x);
              if (!t.ok()) return t.status();
              return BoundaryOf(*t, face);
            };
            Result<TrackedFace> t = TrackEdges(*e, step * d, touched->pitch_m, along_edge);
            if (!t.ok()) {
              set_time();
              return batch->Fail(FailureOf(t.status()));
            }
            tracked = *t;
            if (!t->closed) {
              for (const EdgeLine& line : t->polygon.edges) {
                if (line.points >= 4) lines.push_back(line);
              }
            }
            probe["tracking"] = {{"presses", t->presses},
                                 {"recentred", t->recentred},
                                 {"retried", t->retried},
                                 {"closed", t->closed},
                                 {"events", t->events}};
          }
          break;
        }
      }
      probes.push_back(probe);
      if (came_round()) break;
    }
    set_time();
    const FacePolygon polygon = came_round() ? tracked->polygon : PolygonOf(lines);
    batch->AddObservation(JsonObservation(
        "tactile_edges", "tactile",
        nlohmann::json{{"presses", presses}, {"collisions", collisions}, {"probes", probes}}
            .dump()));
    const size_t n = polygon.edges.size();
    if (n < 3) {
      return batch->Fail(
          FailureKind::kNoResult,
          "found " + std::to_string(n) + " edges of the face; a face needs three or more");
    }
    // Vertices where consecutive edges meet; each edge between its two.
    PostOptions measured = PostOptions::WithStatus(DescriptorStatus::kVerified);
    measured.uncertainty.covariance = {1e-6, 0, 0, 0, 1e-6, 0, 0, 0, 1e-6};
    std::vector<std::optional<Vec3>> corner(n);
    for (size_t i = 0; i < n; ++i) {
      if (!polygon.vertices[i]) continue;
      corner[i] = face.ToWorld(*polygon.vertices[i]);
      EntityRef v = batch->NewEntity(EntityKind::kVertex, surface, "v" + std::to_string(i));
      batch->PostDescriptor(v, "vertex.location", *corner[i], measured);
    }
    std::vector<std::optional<EntityRef>> edge(n);
    for (size_t i = 0; i < n; ++i) {
      const std::optional<Vec3>& a = corner[(i + n - 1) % n];
      const std::optional<Vec3>& b = corner[i];
      if (!a || !b) continue;
      edge[i] = batch->NewEntity(EntityKind::kEdge, surface, "e" + std::to_string(i));
      batch->PostDescriptor(*edge[i], "edge.pose", geometry::Segment3{*a, *b}, measured);
      batch->PostDescriptor(*edge[i], "edge.length", (*b - *a).norm(), measured);
    }
    PostAdjacent(state, surface, face, polygon, corner, edge, batch);
  }

  // The adjacent-surface mechanism (d8): across each traced edge lies a neighbouring face. One
  // of the object's surfaces whose plane (or, not fitted yet, the plane through its measured
  // points) holds the edge (both ends within 3 mm of it, turned at least 12 deg from this face)
  // is it, and the traced surface's surface.adjacent lists it. Where none does, the neighbour
  // is hypothesized on the edge (edge.adjacent_plane): orthogonal to this face through the
  // edge, the reference's assumption until verified. It is no surface of the model: the
  // integration retires it when a surface measured later holds the edge, and what is left is
  // measured by range.verify_adjacent once nothing else is. Where the object was measured above
  // the face just beyond the edge, a wall rises there (a concave edge): the sensors that saw it
  // will find its plane, and nothing is hypothesized.
  static void PostAdjacent(const State& state, EntityId surface, const FaceFrame& face,
                           const FacePolygon& polygon,
                           const std::vector<std::optional<Vec3>>& corner,
                           const std::vector<std::optional<EntityRef>>& edge, ActionBatch* batch) {
    const Entity* object = state.AncestorOfKind(surface, EntityKind::kObject);
    if (object == nullptr) return;
    const size_t n = polygon.edges.size();
    std::vector<EntityId> known;
    std::vector<Vec3> above;  // the object's measured points higher than the face
    for (EntityId other : state.Children(object->id, EntityKind::kSurface)) {
      if (const Descriptor* pts = state.Current(other, "surface.points")) {
        for (const Vec3& x : std::get<std::vector<Vec3>>(pts->value)) {
          if ((x - face.origin).dot(face.n) > 0.003) above.push_back(x);
        }
      }
    }
    for (size_t i = 0; i < n; ++i) {
      const std::optional<Vec3>& a = corner[(i + n - 1) % n];
      const std::optional<Vec3>& b = corner[i];
      if (!a || !b || !edge[i]) continue;
      const Vec2& m = polygon.edges[i].normal;
      const Vec3 out = (m.x() * face.u + m.y() * face.v).normalized();
      std::optional<EntityId> neighbour;
      for (EntityId other : state.Children(object->id, EntityKind::kSurface)) {
        if (other == surface) continue;
        // Its plane; for a surface measured but not yet fitted, the plane through its points.
        const Descriptor* d = state.Current(other, "surface.plane");
        std::optional<geometry::Plane> plane;
        if (d != nullptr) {
          plane = std::get<geometry::Plane>(d->value);
        } else if (const Descriptor* pts = state.Current(other, "surface.points")) {
          const auto& points = std::get<std::vector<Vec3>>(pts->value);
          if (Result<geometry::Plane> fit = geometry::Plane::FromPoints(points); fit.ok())
            plane = *fit;
        }
        if (!plane) continue;
        const geometry::Plane& q = *plane;
        if (std::abs(q.SignedDistance(*a)) < 0.003 && std::abs(q.SignedDistance(*b)) < 0.003 &&
            std::abs(q.normal().dot(out)) > std::sin(geometry::Radians(12)))
          neighbour = other;
      }
      if (neighbour) {
        if (std::find(known.begin(), known.end(), *neighbour) == known.end())
          known.push_back(*neighbour);
        continue;
      }
      const Vec3 along = (*b - *a).normalized();
      bool wall = false;  // a point above the face within 20 mm beyond the edge
      for (const Vec3& x : above) {
        const double t = (x - *a).dot(along), beyond = (x - *a).dot(out);
        wall = wall || (t > 0 && t < (*b - *a).norm() && beyond > -0.002 && beyond < 0.02);
      }
      if (wall) continue;
      Result<geometry::Plane> h = geometry::Plane::Create(out, out.dot(0.5 * (*a + *b)));
      if (!h.ok()) continue;
      // Its direction is an assumption: +-20 deg.
      PostOptions assumed;
      assumed.uncertainty.covariance = {std::pow(geometry::Radians(20), 2), 0, 0, 0.003 * 0.003};
      batch->PostDescriptor(*edge[i], "edge.adjacent_plane", *h, assumed);
    }
    if (!known.empty()) batch->PostDescriptor(surface, "surface.adjacent", known);
  }

 private:
  static constexpr double kMaxTraceN = 120.0;
  // A first contact farther from the pad than this is below the face: past its edge.
  static constexpr double kBelowFaceM = kWindowM + 0.003;
  // Each edge is seen from two or three directions, so that one seen wrongly (a corner under
  // the pad) is outvoted.
  static constexpr int kDirections = 16;
  Spec spec_{"tactile.trace_edges",
             "tactile",
             {"object.position", "object.bbox", "surface.plane"},
             {"edge.pose", "edge.length", "vertex.location", "surface.adjacent"}};
};

// --- tactile.compliance ----------------------------------------------------------------------

// The highest surface of the object facing up (within 30 deg of it), or null.
const geometry::Plane* TopSurface(const State& state, EntityId object, const Vec2& at,
                                  double* height) {
  const geometry::Plane* top = nullptr;
  for (EntityId e : state.Children(object, EntityKind::kSurface)) {
    const Descriptor* plane = state.Current(e, "surface.plane");
    if (plane == nullptr || plane->status == DescriptorStatus::kRejected) continue;
    const geometry::Plane& q = std::get<geometry::Plane>(plane->value);
    if (q.normal().z() < std::cos(M_PI / 6)) continue;
    const double z = (q.offset() - q.normal().head<2>().dot(at)) / q.normal().z();
    if (top != nullptr && z <= *height) continue;
    *height = z;
    top = &q;
  }
  return top;
}

// Objects with a top to press on and no `descriptor` yet: a box with the height of no thin
// object, or a flat box (a camera's) with a surface facing up that high found on it (the
// wrist's touches).
std::vector<EntityId> TopsWithout(const State& state, const std::string& descriptor) {
  std::vector<EntityId> out;
  for (EntityId o : state.EntitiesOfKind(EntityKind::kObject)) {
    const Descriptor* p = state.Current(o, "object.position");
    const Descriptor* b = state.Current(o, "object.bbox");
    if (p == nullptr || b == nullptr || state.Current(o, descriptor) != nullptr) continue;
    const Box3& box = std::get<Box3>(b->value);
    double z = 0;
    const bool top = box.Size().z() >= kThinM ||
                     (box.Size().z() <= 0 &&
                      TopSurface(state, o, std::get<Vec3>(p->value).head<2>(), &z) != nullptr &&
                      z - box.min().z() >= kThinM);
    if (top) out.push_back(o);
  }
  return out;
}

// The pad flat on the object's top over `at`, kWindowM off it: pressed along the top's normal
// where a surface facing up is known (a slanted top meets a level pad on a few taxels, which a
// press takes past their full scale), else level over the box.
Pose OnTop(const State& state, EntityId object, const Vec3& at, const Box3& box,
           const Pose& mount) {
  double z = 0;
  if (const geometry::Plane* top = TopSurface(state, object, at.head<2>(), &z))
    return FlangeFor(mount, Vec3(at.x(), at.y(), z) + kWindowM * top->normal(), -top->normal());
  const Vec3 window(at.x(), at.y(), box.max().z() + kWindowM);
  const Vec3 press = -Vec3::UnitZ();
  return FlangeFor(mount, window, press);
}

// How far the pad's taxel that took the press first (the deepest: the highest reading) is
// pressed in; -1 when it is pressed past its full scale and the reading cannot say.
double PadGive(const drivers::TactileImprint& imprint) {
  float deepest = 0;
  for (float v : imprint.pressure) deepest = std::max(deepest, v);
  return deepest >= 0.95f ? -1 : deepest * imprint.full_scale_m;
}

// A mechanism that presses the pad flat on an object's top (OnTop) for its one product: offered
// for the objects with a top to press on and without it.
class TopPressSource : public KnowledgeSource {
 public:
  explicit TopPressSource(Spec spec) : spec_(std::move(spec)) {}
  const Spec& spec() const override { return spec_; }

  std::vector<EntityId> Targets(const State& state) const override {
    return TopsWithout(state, spec_.produces.front());
  }

  void Run(EntityId object, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    Pad pad;
    Vec3 at;
    Box3 box;
    if (!OpenPad(devices, batch, &pad) || !ReadObject(state, object, batch, &at, &box)) return;
    Press(state, object, pad, OnTop(state, object, at, box, pad.mount), at, box, batch);
  }

 private:
  // The press and what it gives, with the pad over the top at `flange`.
  virtual void Press(const State& state, EntityId object, const Pad& pad, const Pose& flange,
                     const Vec3& at, const Box3& box, ActionBatch* batch) = 0;
  Spec spec_;
};

// The object's stiffness from the pad alone, for a cell without the wrist (section 4.3.1's
// compliance test by touch): two presses on the top, light and firm; the pad travels on from
// first contact by its own taxels' give (what their readings say: reading x full-scale depth)
// and the object's. The object's give between the two presses over the force gained is its
// stiffness; a rigid one gives nothing the readings can tell, and its stiffness is stated as
// the bound that leaves.
class ComplianceSource final : public TopPressSource {
 public:
  ComplianceSource()
      : TopPressSource(
            {"tactile.compliance", "tactile", {"object.position"}, {"object.compliance"}}) {}

 private:
  void Press(const State&, EntityId object, const Pad& pad, const Pose& flange, const Vec3&,
             const Box3&, ActionBatch* batch) override {
    // Light, then firm; a firm press that takes a taxel past its full scale (a top that meets
    // the pad at a slant, on a few taxels) is made again lighter, twice at most.
    std::vector<drivers::TactileImprint> presses;
    double firm = kFirmN;
    for (int attempt = 0; presses.size() < 2 && attempt < 4; ++attempt) {
      const double force = presses.empty() ? kLightN : firm;
      Result<drivers::TactileImprint> r =
          RetryOnTimeout([&] { return pad.sensor->Press(flange, force); });
      pad.SetTime(batch);
      if (!r.ok()) return batch->Fail(FailureOf(r.status()));
      if (r->first_contact_m < 0 || r->first_contact_m > kWindowM + 0.003) {
        return batch->Fail(FailureKind::kNoReading,
                           "no contact: the pad found no top within 3 mm of the box's");
      }
      if (PadGive(*r) < 0) {
        if (presses.empty()) break;  // even the light press
        firm = 0.5 * (firm + kLightN);
        continue;
      }
      presses.push_back(*r);
    }
    if (presses.size() < 2) {
      return batch->Fail(FailureKind::kNoResult,
                         "no result: a taxel was pressed past its full scale at " +
                             std::to_string(presses.empty() ? kLightN : firm) +
                             " N (the top meets the pad on too few taxels)");
    }
    // The object's give under each press: the travel less the pad's own.
    const auto give = [](const drivers::TactileImprint& i) { return i.travel_m - PadGive(i); };
    const double gained_n = presses[1].force_n - presses[0].force_n;
    const double depth = give(presses[1]) - give(presses[0]);
    // What the readings can tell: their noise and cross-talk over the full-scale depth.
    const double resolution = 0.1 * presses[0].full_scale_m;
    const bool rigid = depth <= resolution;
    const double k = gained_n / std::max(depth, resolution);
    // A bound only as firm as the force the press could gain: too weak a one tells nothing.
    if (rigid && k < kLeastBoundNPerM) {
      return batch->Fail(FailureKind::kNoResult,
                         "no result: the object gave nothing the pad could tell, but the press "
                         "gained only " +
                             std::to_string(gained_n) +
                             " N before a taxel reached its full scale: rigid or not, it is "
                             "stiffer than " +
                             std::to_string(k) + " N/m, too weak a bound to tell a foam");
    }
    nlohmann::json meta = nlohmann::json::array();
    for (const drivers::TactileImprint& i : presses) {
      meta.push_back({{"force_n", i.force_n},
                      {"first_contact_m", i.first_contact_m},
                      {"travel_m", i.travel_m},
                      {"pad_give_m", PadGive(i)}});
    }
    batch->AddObservation(JsonObservation(
        "tactile_press", "tactile",
        nlohmann::json{{"presses", meta}, {"depth_m", depth}, {"rigid", rigid}}.dump()));
    PostOptions post;
    const double sigma = rigid ? k : k * std::hypot(0.05, resolution / depth);
    post.uncertainty.covariance = {sigma * sigma};
    batch->PostDescriptor(object, "object.compliance", k, post);
  }

 private:
  static constexpr double kLightN = 1.0, kFirmN = 6.0;
  // The reference's foams are some thousands of N/m; a rigid block's bound must be well above.
  static constexpr double kLeastBoundNPerM = 40000;
};

// --- tactile.surface_type --------------------------------------------------------------------

// The object's surface type from one flat press of its top (ImprintType): a face under the pad
// (flat, with an edge or a corner of it under the pad too) is planar; readings on no plane are
// curved; flat readings inside a boundary no one or two straight lines make (a peg's top) are
// planar and curved.
class SurfaceTypeSource final : public TopPressSource {
 public:
  SurfaceTypeSource()
      : TopPressSource({"tactile.surface_type",
                        "tactile",
                        {"object.position", "object.bbox"},
                        {"object.surface_type"}}) {}

 private:
  void Press(const State& state, EntityId object, const Pad& pad, const Pose& flange,
             const Vec3& at, const Box3& box, ActionBatch* batch) override {
    // Room to press into: the top's height over the table.
    double z = box.max().z();
    TopSurface(state, object, at.head<2>(), &z);
    const double room = std::max(box.Size().z(), z - box.min().z());
    Result<FlatPress> press = PressFlat(*pad.sensor, flange, room, kMaxPressN, kWindowM + 0.003);
    pad.SetTime(batch);
    if (!press.ok()) return batch->Fail(FailureOf(press.status()));
    if (press->first_contact_m < 0 || press->first_contact_m > kWindowM + 0.003) {
      return batch->Fail(FailureKind::kNoReading,
                         "no contact: the pad found no top within 3 mm of the box's");
    }
    const ImprintType type = ClassifyImprint(press->raw);
    nlohmann::json lines = nlohmann::json::array();
    for (const ImprintType::Line& l : type.lines) {
      lines.push_back({{"point", {l.point.x(), l.point.y()}},
                       {"direction", {l.direction.x(), l.direction.y()}},
                       {"points", l.points}});
    }
    batch->AddObservation(JsonObservation(
        "tactile_surface_type", "tactile",
        nlohmann::json{
            {"kind", type.kind}, {"why", type.why}, {"lines", lines}, {"angle_deg", type.angle_deg}}
            .dump()));
    if (type.kind == "none") return batch->Fail(FailureKind::kNoReading, "no contact: " + type.why);
    PostOptions post;
    post.uncertainty.confidence = 0.85;
    const std::string surface = type.kind != "curved" ? "planar"
                                : type.flat_readings  ? "planar and curved"
                                                      : "curved";
    batch->PostDescriptor(object, "object.surface_type", surface, post);
  }
};

}  // namespace

void AddTactileSources(KnowledgeSourceList* list) {
  list->push_back(std::make_unique<CompositeImprintSource>());
  list->push_back(std::make_unique<TraceEdgesSource>());
  list->push_back(std::make_unique<ComplianceSource>());
  list->push_back(std::make_unique<SurfaceTypeSource>());
}

}  // namespace aex::knowledge_sources::tactile
