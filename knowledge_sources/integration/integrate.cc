#include "knowledge_sources/integration/integrate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>

#include "geometry/polyhedron.h"
#include "knowledge_sources/integration/coverage.h"
#include "knowledge_sources/integration/pose_doubt.h"
#include "modeler/evidence_model.h"
#include "modeler/features.h"

namespace aex::knowledge_sources::integration {

namespace {

using namespace aex::blackboard;
using geometry::Vec3;
using nlohmann::json;

struct Estimate {
  EntityId surface = 0;
  const Descriptor* plane = nullptr;
  modeler::SensedPlane sensed;
};

modeler::SensedPlane ToSensed(const Descriptor& d, const Options& o) {
  const auto& p = std::get<geometry::Plane>(d.value);
  modeler::SensedPlane s{p.normal(), p.offset(), o.default_sigma_normal_rad,
                         o.default_sigma_offset_m};
  const auto& c = d.uncertainty.covariance;
  if (c.size() == 4 && c[0] >= 0 && c[3] >= 0) {
    s.sigma_normal_rad = std::sqrt(c[0]);
    s.sigma_offset_m = std::sqrt(c[3]);
  }
  return s;
}

PostOptions Posted(DescriptorStatus status, const Descriptor* old) {
  PostOptions o = PostOptions::WithStatus(status);
  if (old != nullptr) o.supersedes = old->id;
  return o;
}

json Vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

// The area of a face of the polyhedron.
double FaceArea(const geometry::Polyhedron& poly, const geometry::PolyFace& f) {
  std::vector<Vec3> corners;
  for (int v : f.loop) corners.push_back(poly.vertices[v]);
  return geometry::PolygonArea(corners);
}

// A face for a measurement to settle: the centre of its corners, its outward normal, its area
// and its corners.
json FaceToVerify(const std::vector<Vec3>& corners, const Vec3& normal, double area) {
  Vec3 centre = Vec3::Zero();
  json list = json::array();
  for (const Vec3& c : corners) {
    centre += c / static_cast<double>(corners.size());
    list.push_back(Vec(c));
  }
  return {{"point", Vec(centre)}, {"normal", Vec(normal)}, {"area_m2", area}, {"corners", list}};
}

std::string Mm(double m) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f mm", 1000 * m);
  return text;
}

std::string Category(const State& s, EntityId object, const Options& o, const modeler::Model* model,
                     bool concave_evidence) {
  if (const Descriptor* c = s.Current(object, "object.compliance")) {
    if (std::get<double>(c->value) < o.compliant_below_n_per_m) return "compliant";
  }
  // The height: the box's, or for a flat box (a camera's, on the table) the model's top over
  // it (the model's own bounds reach a margin below the table).
  double height = 0, base = NAN;
  if (const Descriptor* b = s.Current(object, "object.bbox")) {
    height = std::get<geometry::Box3>(b->value).Size().z();
    base = std::get<geometry::Box3>(b->value).min().z();
  }
  if (height <= 0 && model != nullptr && model->ok()) {
    const geometry::Box3 bounds = model->polyhedron.Bounds();
    height = bounds.max().z() - (std::isnan(base) ? bounds.min().z() : base);
  }
  if (height > 0 && height < o.thin_height_m) return "thin";
  if (model == nullptr || !model->ok()) return "unknown";
  return concave_evidence ? "concave" : "convex";
}

// A side of the box that a view of the laser aimed at found no face on (nothing, or only
// faces measured elsewhere), or that cuts no more than a sliver too small or too narrow (under
// 3 mm) to verify, and that the sensed planes close within a centimetre beyond it, is no face:
// the box (the camera's outline, scan lines 6 mm apart) fell short of the object there and cut
// a corner off that sensed faces bound. Such a side is moved out (in `model_options`' bounds,
// `model` built again); where the model then has no face on it, it stays out.
//
// `build` makes the model within given bounds (the convex one by clipping, or the one from the
// evidence for a concave object).
using ModelBuilder = std::function<modeler::Model(const modeler::ModelOptions&)>;

// The sides of the bounds (as Model::box_faces numbers them: -1 - 2 * axis, one less for the
// high side) that faces of `model` lie on.
std::vector<int> BoxSidesOf(const modeler::Model& model, const modeler::ModelOptions& options) {
  std::vector<int> out;
  if (!options.bounds || !model.ok()) return out;
  const geometry::Polyhedron& poly = model.polyhedron;
  for (const auto& f : poly.faces) {
    const geometry::Plane& p = poly.planes[f.plane];
    for (int axis = 0; axis < 3; ++axis) {
      for (const bool low : {true, false}) {
        const double at = low ? -(options.bounds->min()[axis] - options.bounds_margin_m)
                              : options.bounds->max()[axis] + options.bounds_margin_m;
        if (std::abs(p.normal()[axis] - (low ? -1 : 1)) > 1e-9 || std::abs(p.offset() - at) > 1e-7)
          continue;
        const int side = -1 - (2 * axis + (low ? 0 : 1));
        if (std::find(out.begin(), out.end(), side) == out.end()) out.push_back(side);
      }
    }
  }
  std::sort(out.rbegin(), out.rend());
  return out;
}

void GiveWayBoxSides(const State& s, EntityId object, const ModelBuilder& build,
                     const Options& options, modeler::ModelOptions* model_options,
                     modeler::Model* model) {
  constexpr double kSlack = 0.01;
  // A face narrower than this is the box falling short of a corner (its sides come from scan
  // lines and a silhouette, good to a millimetre or two), however tall.
  constexpr double kSliverWidth = 0.003;
  json views = json::array();
  if (const Descriptor* v = s.Current(object, "object.views")) {
    views = json::parse(std::get<JsonText>(v->value).text, nullptr, false);
    if (!views.is_array()) views = json::array();
  }
  for (const int side : BoxSidesOf(*model, *model_options)) {
    if (side == -5) continue;  // below: the table
    const int axis = (-1 - side) / 2;
    const bool low = (-1 - side) % 2 == 0;
    Vec3 n = Vec3::Zero();
    n[axis] = low ? -1 : 1;
    const geometry::Box3& bounds = *model_options->bounds;
    const double at = low ? bounds.min()[axis] - model_options->bounds_margin_m
                          : bounds.max()[axis] + model_options->bounds_margin_m;
    bool looked = false;
    for (const json& w : views) {
      if (!w.is_object() || !w.contains("face") || !w["face"].is_object()) continue;
      const json& f = w["face"];
      const json wn = f.value("normal", json()), wp = f.value("point", json());
      if (!wn.is_array() || wn.size() != 3 || !wp.is_array() || wp.size() != 3 ||
          !wn[axis].is_number() || !wp[axis].is_number())
        continue;
      const std::string outcome = w.value("outcome", "");
      if (outcome != "nothing" && outcome != "confirmed") continue;
      looked = looked || (std::abs(wn[axis].get<double>() - n[axis]) < 1 - std::cos(0.17) &&
                          std::abs(wp[axis].get<double>() - at) < 0.008);
    }
    double area = 0;    // of the model's faces on this side
    double widest = 0;  // the widest of them: its area over its longest chord
    const geometry::Polyhedron& poly = model->polyhedron;
    for (const auto& f : poly.faces) {
      const geometry::Plane& p = poly.planes[f.plane];
      if (f.is_hole || p.normal().dot(n) < 0.999 || std::abs(p.offset() - n[axis] * at) > 1e-7)
        continue;
      const double a = FaceArea(poly, f);
      double chord = 0;
      for (int u : f.loop) {
        for (int v : f.loop) chord = std::max(chord, (poly.vertices[u] - poly.vertices[v]).norm());
      }
      area += a;
      if (chord > 0) widest = std::max(widest, a / chord);
    }
    if (!looked && area >= options.least_face_m2 && widest >= kSliverWidth) continue;
    Vec3 lo = bounds.min(), hi = bounds.max();
    (low ? lo[axis] : hi[axis]) += low ? -kSlack : kSlack;
    modeler::ModelOptions wider = *model_options;
    wider.bounds = geometry::Box3(lo, hi);
    modeler::Model trial = build(wider);
    const std::vector<int> open = BoxSidesOf(trial, wider);
    if (trial.ok() && std::find(open.begin(), open.end(), side) == open.end()) {
      *model_options = wider;
      *model = std::move(trial);
    }
  }
}

}  // namespace

Outcome Integrate(const State& state, EntityId object, const Options& options,
                  ActionBatch* out_batch) {
  const State* s = &state;
  ActionBatch& batch = *out_batch;
  Outcome out;
  const Entity* obj = s->entity(object);
  if (obj == nullptr || obj->kind != EntityKind::kObject) {
    batch.Fail(FailureKind::kTargetGone, "integration: entity " + std::to_string(object) +
                                             " is not an object on the blackboard");
    return out;
  }

  // 1. Fuse the live plane estimates, verified ones first so that they survive merges.
  std::vector<Estimate> estimates;
  std::vector<Vec3> confirmed, rejected;
  std::vector<const Descriptor*> pending_vertices;
  for (EntityId surface : s->Children(object, EntityKind::kSurface)) {
    if (const Descriptor* d = s->Current(surface, "surface.plane")) {
      estimates.push_back({surface, d, ToSensed(*d, options)});
    }
    for (EntityId v : s->Children(surface, EntityKind::kVertex)) {
      for (const Descriptor* d : s->History(v, "vertex.location")) {
        const Vec3& x = std::get<Vec3>(d->value);
        if (d->status == DescriptorStatus::kVerified) confirmed.push_back(x);
        if (d->status == DescriptorStatus::kRejected) rejected.push_back(x);
        if (d->status == DescriptorStatus::kHypothesized) pending_vertices.push_back(d);
      }
    }
  }
  std::stable_sort(estimates.begin(), estimates.end(), [](const Estimate& a, const Estimate& b) {
    return (a.plane->status == DescriptorStatus::kVerified) >
           (b.plane->status == DescriptorStatus::kVerified);
  });
  out.estimates = static_cast<int>(estimates.size());
  modeler::FusionOptions fusion = options.fusion;
  if (const Descriptor* p = s->Current(object, "object.position")) {
    fusion.reference_point = std::get<Vec3>(p->value);
  } else if (const Descriptor* b = s->Current(object, "object.bbox")) {
    fusion.reference_point = std::get<geometry::Box3>(b->value).Center();
  }
  std::vector<modeler::SensedPlane> sensed;
  for (const Estimate& e : estimates) sensed.push_back(e.sensed);
  std::vector<modeler::FusedPlane> groups = modeler::FusePlanes(sensed, fusion);
  // The points sensing touched on a fused surface, of all its estimates.
  const auto points_of = [&](const modeler::FusedPlane& group) {
    std::vector<Vec3> points;
    for (int m : group.members) {
      if (const Descriptor* p = s->Current(estimates[m].surface, "surface.points")) {
        const auto& pts = std::get<std::vector<Vec3>>(p->value);
        points.insert(points.end(), pts.begin(), pts.end());
      }
    }
    return points;
  };

  std::vector<EntityId> survivor(groups.size());
  std::vector<DescriptorStatus> status(groups.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    const Estimate& first = estimates[groups[g].members.front()];
    survivor[g] = first.surface;
    bool verified = false;
    for (int m : groups[g].members)
      verified |= estimates[m].plane->status == DescriptorStatus::kVerified;
    status[g] = verified ? DescriptorStatus::kVerified : DescriptorStatus::kHypothesized;
    if (groups[g].members.size() < 2) continue;
    const modeler::SensedPlane& f = groups[g].plane;
    PostOptions post = Posted(status[g], first.plane);
    post.uncertainty.covariance = {f.sigma_normal_rad * f.sigma_normal_rad, 0, 0,
                                   f.sigma_offset_m * f.sigma_offset_m};
    batch.PostDescriptor(first.surface, "surface.plane",
                         *geometry::Plane::Create(f.normal, f.offset), post);
    for (size_t k = 1; k < groups[g].members.size(); ++k) {
      const Estimate& e = estimates[groups[g].members[k]];
      batch.ChangeStatus(e.plane->id, DescriptorStatus::kSuperseded,
                         "fused into surface " + std::to_string(first.surface));
      ++out.merged;
    }
  }

  // A surface measured once whose points lie on a verified surface's plane (80 % of them within
  // 1 mm; the planes within 15 deg) is that face, its plane tilted by a patch too small to tell
  // it (or one that reached over an edge): superseded by it, and no plane of the model. So is
  // one of five points or more that lie, within the laser's noise, on verified surfaces near
  // them (80 % of them within 0.6 mm of one or another, each within 15 mm of that surface's
  // points), whatever its plane: a patch a few millimetres across at an edge or straddling it,
  // that passed the patch's flatness check with a plane a blend of the faces', 16-23 deg off
  // (random-convex-1001 o3's and 1023 o2's sides, 1021 o3's corner: a face of the model of
  // 70-80 mm2, never verified).
  {
    std::vector<bool> drop(groups.size(), false);
    std::vector<std::vector<Vec3>> group_points(groups.size());
    for (size_t g = 0; g < groups.size(); ++g) group_points[g] = points_of(groups[g]);
    for (size_t g = 0; g < groups.size(); ++g) {
      if (status[g] == DescriptorStatus::kVerified) continue;
      const std::vector<Vec3>& points = group_points[g];
      if (points.size() < 3) continue;
      const auto supersede = [&](const std::string& why) {
        drop[g] = true;
        for (int m : groups[g].members)
          batch.ChangeStatus(estimates[m].plane->id, DescriptorStatus::kSuperseded, why);
      };
      for (size_t h = 0; h < groups.size() && !drop[g]; ++h) {
        const modeler::SensedPlane& q = groups[h].plane;
        if (h == g || drop[h] || status[h] != DescriptorStatus::kVerified ||
            q.normal.dot(groups[g].plane.normal) < std::cos(15 * M_PI / 180))
          continue;
        size_t on = 0;
        for (const Vec3& x : points) on += std::abs(q.normal.dot(x) - q.offset) < 0.001;
        if (on * 10 < points.size() * 8) continue;
        supersede(std::to_string(on) + " of its " + std::to_string(points.size()) +
                  " points lie on surface " + std::to_string(survivor[h]) +
                  "'s plane: the same face");
      }
      if (drop[g] || points.size() < 5) continue;
      size_t explained = 0;
      std::set<EntityId> on_whom;
      for (const Vec3& x : points) {
        for (size_t h = 0; h < groups.size(); ++h) {
          const modeler::SensedPlane& q = groups[h].plane;
          if (h == g || drop[h] || status[h] != DescriptorStatus::kVerified ||
              std::abs(q.normal.dot(x) - q.offset) > options.explained_m ||
              std::none_of(group_points[h].begin(), group_points[h].end(),
                           [&](const Vec3& y) { return (x - y).norm() < 0.015; }))
            continue;
          ++explained;
          on_whom.insert(survivor[h]);
          break;
        }
      }
      if (explained * 10 < points.size() * 8) continue;
      std::string whom;
      for (EntityId e : on_whom) whom += (whom.empty() ? "" : ", ") + std::to_string(e);
      supersede(std::to_string(explained) + " of its " + std::to_string(points.size()) +
                " points lie within " + Mm(options.explained_m) + " of " +
                (on_whom.size() > 1 ? "surfaces " + whom + "' planes: a patch across their edge"
                                    : "surface " + whom + "'s plane: a patch at its edge"));
    }
    size_t kept = 0;
    for (size_t g = 0; g < groups.size(); ++g) {
      if (drop[g]) continue;
      if (kept != g) {
        groups[kept] = std::move(groups[g]);
        survivor[kept] = survivor[g];
        status[kept] = status[g];
      }
      ++kept;
    }
    groups.resize(kept);
    survivor.resize(kept);
    status.resize(kept);
  }
  out.surfaces = static_cast<int>(groups.size());

  // A neighbour the pad hypothesized across a haptic edge is explained once a surface holds
  // that edge (both ends within 2.5 mm of its plane, its direction within 5 deg, facing out
  // across it): retired, so that nothing measures it.
  for (EntityId surface : s->Children(object, EntityKind::kSurface)) {
    for (EntityId e : s->Children(surface, EntityKind::kEdge)) {
      const Descriptor* h = s->Current(e, "edge.adjacent_plane");
      const Descriptor* pose = s->Current(e, "edge.pose");
      if (h == nullptr || pose == nullptr || h->status != DescriptorStatus::kHypothesized) continue;
      const auto& seg = std::get<geometry::Segment3>(pose->value);
      const Vec3 across = std::get<geometry::Plane>(h->value).normal();
      for (size_t g = 0; g < groups.size(); ++g) {
        const modeler::SensedPlane& q = groups[g].plane;
        if (survivor[g] == surface || q.normal.dot(across) < 0.2 ||
            std::abs(q.normal.dot(seg.a) - q.offset) > 0.0025 ||
            std::abs(q.normal.dot(seg.b) - q.offset) > 0.0025 ||
            std::abs(q.normal.dot(seg.Direction())) > std::sin(5 * M_PI / 180))
          continue;
        batch.ChangeStatus(
            h->id, DescriptorStatus::kSuperseded,
            "explained: surface " + std::to_string(survivor[g]) + " holds the haptic edge");
        break;
      }
    }
  }

  // 2. The model of the fused planes, inside the sensed bounding box when it has a height.
  std::vector<modeler::SensedPlane> planes;
  for (const auto& g : groups) planes.push_back(g.plane);
  modeler::ModelOptions model_options = options.model;
  if (const Descriptor* b = s->Current(object, "object.bbox")) {
    geometry::Box3 box = std::get<geometry::Box3>(b->value);
    // A flat box (a camera's) reaches as high as what was measured on the object.
    if (box.Size().z() <= 0) {
      for (EntityId e : s->Children(object, EntityKind::kSurface)) {
        if (const Descriptor* p = s->Current(e, "surface.points")) {
          for (const Vec3& x : std::get<std::vector<Vec3>>(p->value)) {
            if (x.z() > box.max().z()) box.Extend(Vec3(box.Center().x(), box.Center().y(), x.z()));
          }
        }
      }
    }
    // What sensing measured on the object is inside it, wherever the box had its sides (a
    // box from coarse scans can stop short of a sloped top's peak).
    if (box.Size().minCoeff() > 0) {
      for (EntityId e : s->Children(object, EntityKind::kSurface)) {
        if (const Descriptor* p = s->Current(e, "surface.points")) {
          for (const Vec3& x : std::get<std::vector<Vec3>>(p->value)) box.Extend(x);
        }
      }
    }
    if (box.Size().minCoeff() > 0 && !model_options.bounds) {
      model_options.bounds = box;
      model_options.bounds_margin_m = std::max(model_options.bounds_margin_m, 0.003);
    }
  }
  std::optional<modeler::Model> model;
  if (!planes.empty()) model = modeler::BuildByClipping(planes, model_options);
  if (model && model->ok() && model_options.bounds && !model->box_faces.empty()) {
    GiveWayBoxSides(
        *s, object,
        [&](const modeler::ModelOptions& o) { return modeler::BuildByClipping(planes, o); },
        options, &model_options, &*model);
  }
  // The points sensing touched on each fused surface.
  modeler::Evidence evidence;
  evidence.patches.resize(groups.size());
  bool touched_outside = false;
  std::vector<Contradiction> contradictions;
  for (size_t g = 0; g < groups.size(); ++g) {
    evidence.patches[g] = points_of(groups[g]);
    double worst = 0;
    size_t worst_plane = 0;
    for (const Vec3& x : evidence.patches[g]) {
      for (size_t q = 0; q < planes.size(); ++q) {
        const double out_m = planes[q].normal.dot(x) - planes[q].offset;
        if (out_m > worst) worst = out_m, worst_plane = q;
      }
    }
    if (worst > options.vertex_match_m) {
      touched_outside = true;
      contradictions.push_back({"points measured on surface " + std::to_string(survivor[g]) +
                                    " lie " + Mm(worst) + " outside surface " +
                                    std::to_string(survivor[worst_plane]) + "'s plane",
                                worst});
    }
  }
  // Points outside the object's box across the table (a camera's silhouette contains what is
  // on the table, a scan's box what it crossed).
  if (const Descriptor* b = s->Current(object, "object.bbox")) {
    const geometry::Box3& box = std::get<geometry::Box3>(b->value);
    for (size_t g = 0; g < groups.size(); ++g) {
      double worst = 0;
      for (const Vec3& x : evidence.patches[g]) {
        for (int k = 0; k < 2; ++k)
          worst = std::max({worst, box.min()[k] - x[k], x[k] - box.max()[k]});
      }
      if (worst > options.outside_box_m) {
        contradictions.push_back({"points measured on surface " + std::to_string(survivor[g]) +
                                      " lie " + Mm(worst) + " outside the object's box (" +
                                      b->provenance.knowledge_source + ")",
                                  worst});
      }
    }
  }
  for (const Vec3& x : rejected) {
    contradictions.push_back({"a vertex of the model was not found at (" + Mm(x.x()) + ", " +
                                  Mm(x.y()) + ", " + Mm(x.z()) + ")",
                              options.vertex_match_m});
  }
  // Sensing touched material outside the convex model of the planes, or found one of its
  // vertices absent: the object is concave. Rebuild it from the planes' arrangement with what
  // sensing touched on each surface.
  out.concave_evidence = touched_outside || !rejected.empty();
  std::vector<modeler::BuriedFace> buried;
  if (out.concave_evidence && model_options.bounds && planes.size() >= 4) {
    evidence.confirmed_vertices = confirmed;
    evidence.rejected_vertices = rejected;
    modeler::EvidenceOptions evidence_options;
    evidence_options.model = model_options;
    evidence_options.vertex_match_m = options.vertex_match_m;
    modeler::EvidenceModel concave = modeler::BuildFromEvidence(planes, evidence, evidence_options);
    if (concave.model.ok()) {
      model = std::move(concave.model);
      buried = std::move(concave.buried);
      out.concave_model = true;
      // The concave model reaches where the convex one did not (an L's other arm): the box may
      // fall short of the object there too.
      GiveWayBoxSides(
          *s, object,
          [&](const modeler::ModelOptions& o) {
            modeler::EvidenceOptions e = evidence_options;
            e.model = o;
            return modeler::BuildFromEvidence(planes, evidence, e).model;
          },
          options, &evidence_options.model, &*model);
    } else {
      out.model_message = "the planes cannot explain a rejected vertex: " + concave.model.message;
    }
  }
  out.model_status = model ? model->status : modeler::ModelStatus::kInsufficient;
  if (out.model_message.empty()) {
    out.model_message = model ? model->message : "no surface of the object has been sensed yet";
  }
  if (model && model->ok()) {
    const auto& poly = model->polyhedron;
    json j;
    j["planes"] = json::array();
    bool all_verified = model->box_faces.empty();
    // The model's planes are the fused ones in order, except for a model rebuilt from
    // evidence, whose planes are matched back to the fused surfaces.
    std::vector<int> group_of(poly.planes.size(), -1);
    for (size_t q = 0; q < poly.planes.size(); ++q) {
      if (!out.concave_model) {
        group_of[q] = q < groups.size() ? static_cast<int>(q) : -1;
        continue;
      }
      for (size_t g = 0; g < groups.size(); ++g) {
        if (poly.planes[q].normal().dot(groups[g].plane.normal) > 1 - 1e-9 &&
            std::abs(poly.planes[q].offset() - groups[g].plane.offset) < 1e-9) {
          group_of[q] = static_cast<int>(g);
        }
      }
    }
    for (size_t q = 0; q < poly.planes.size(); ++q) {
      const int g = group_of[q];
      const bool sensed_plane = g >= 0;
      json pj = {{"normal", Vec(poly.planes[q].normal())}, {"offset", poly.planes[q].offset()}};
      pj["status"] = sensed_plane ? Name(status[g]) : "bounding_box";
      if (sensed_plane) pj["surface"] = survivor[g];
      if (!sensed_plane || status[g] != DescriptorStatus::kVerified) all_verified = false;
      j["planes"].push_back(pj);
    }
    // The features of what was sensed: a face the bounding box closes is no surface found.
    std::vector<bool> is_sensed(poly.planes.size());
    for (size_t q = 0; q < poly.planes.size(); ++q) is_sensed[q] = group_of[q] >= 0;
    const modeler::Features features = modeler::SensedFeatures(poly, is_sensed);
    // A vertex on a box face is where the box cuts the model, not a corner of the object.
    std::vector<bool> on_box(poly.vertices.size(), false);
    for (const auto& f : poly.faces) {
      if (is_sensed[f.plane]) continue;
      for (int v : f.loop) on_box[v] = true;
    }
    j["vertices"] = json::array();
    for (const Vec3& v : poly.vertices) j["vertices"].push_back(Vec(v));
    j["faces"] = json::array();
    for (const auto& f : poly.faces) j["faces"].push_back({{"plane", f.plane}, {"loop", f.loop}});
    j["features"] = {{"surfaces", features.surfaces},
                     {"vertices", features.vertices},
                     {"edges", features.edges},
                     {"parallel_pairs", features.parallel_pairs},
                     {"volume_m3", features.volume_m3}};
    j["complete"] = model->box_faces.empty() && poly.SurfacesWithFewerThanTwoNeighbours().empty();
    const std::string text = j.dump();
    const Descriptor* old = s->Current(object, "object.model");
    if (old == nullptr || std::get<JsonText>(old->value).text != text || out.merged > 0) {
      batch.PostDescriptor(
          object, "object.model", JsonText{text},
          Posted(all_verified ? DescriptorStatus::kVerified : DescriptorStatus::kHypothesized,
                 old));
      out.model_posted = true;
    }
    out.vertices = features.vertices;

    // 4. Verification requests: model vertices that no sensing has confirmed.
    json requests = json::array();
    for (size_t v = 0; v < poly.vertices.size(); ++v) {
      if (on_box[v]) continue;
      const Vec3& x = poly.vertices[v];
      auto near = [&](const Vec3& y) { return (x - y).norm() <= options.vertex_match_m; };
      if (std::any_of(confirmed.begin(), confirmed.end(), near)) continue;
      if (std::any_of(rejected.begin(), rejected.end(), near)) continue;
      ++out.unconfirmed;
      const auto pending =
          std::find_if(pending_vertices.begin(), pending_vertices.end(),
                       [&](const Descriptor* d) { return near(std::get<Vec3>(d->value)); });
      if (pending != pending_vertices.end()) {
        requests.push_back({{"location", Vec(x)}});
        continue;
      }
      // A vertex of the model hangs under the surface of the first face through it.
      EntityId surface = 0;
      for (const auto& f : poly.faces) {
        if (group_of[f.plane] >= 0 &&
            std::find(f.loop.begin(), f.loop.end(), static_cast<int>(v)) != f.loop.end()) {
          surface = survivor[group_of[f.plane]];
          break;
        }
      }
      if (surface == 0) continue;
      EntityRef vertex = batch.NewEntity(EntityKind::kVertex, surface, "v" + std::to_string(v));
      PostOptions hypo = PostOptions::WithStatus(DescriptorStatus::kHypothesized);
      hypo.uncertainty.confidence = 0.5;
      batch.PostDescriptor(vertex, "vertex.location", x, hypo);
      requests.push_back({{"location", Vec(x)}});
      ++out.requests_posted;
    }
    json surfaces = json::array();
    for (size_t g = 0; g < groups.size(); ++g) {
      if (status[g] == DescriptorStatus::kHypothesized) surfaces.push_back(survivor[g]);
    }
    // Faces of the model that no sensor measured (the bounding box closes it there), then
    // those measured but not verified, each kind largest first, each with its reason, its
    // centre, outward normal and corners, for a measurement that settles it: the model-driven
    // verification of reference section 5.3, made general.
    // A measured face's patch: its centre on the plane, and its points' extent along an axis.
    const auto patch_frame = [&](int g) -> Vec3 {
      const std::vector<Vec3>& points = evidence.patches[g];
      Vec3 centre = Vec3::Zero();
      for (const Vec3& x : points) centre += x / static_cast<double>(points.size());
      return centre -
             (groups[g].plane.normal.dot(centre) - groups[g].plane.offset) * groups[g].plane.normal;
    };
    const auto extent = [&](int g, const Vec3& origin, const Vec3& axis) {
      double lo = 1e9, hi = -1e9;
      for (const Vec3& x : evidence.patches[g]) {
        lo = std::min(lo, (x - origin).dot(axis));
        hi = std::max(hi, (x - origin).dot(axis));
      }
      return std::pair{lo, hi};
    };
    // The rectangle a face's measured points span on its plane, moved `ahead_m` along its
    // normal: its corners and its area.
    const auto patch_rectangle = [&](int g, double ahead_m) {
      const Vec3 n = groups[g].plane.normal;
      const Vec3 centre = patch_frame(g) + ahead_m * n;
      const auto [t1, t2] = geometry::PlaneBasis(n);
      const auto [lo1, hi1] = extent(g, centre, t1);
      const auto [lo2, hi2] = extent(g, centre, t2);
      std::vector<Vec3> corners;
      for (const auto& [u, w] : {std::pair{lo1, lo2}, {hi1, lo2}, {hi1, hi2}, {lo1, hi2}})
        corners.push_back(centre + u * t1 + w * t2);
      return std::pair{corners, (hi1 - lo1) * (hi2 - lo2)};
    };
    json faces = json::array(), unverified = json::array();
    for (const auto& f : poly.faces) {
      if (f.is_hole || f.loop.size() < 3) continue;
      const int g = group_of[f.plane];
      if (is_sensed[f.plane] && (g < 0 || status[g] == DescriptorStatus::kVerified)) continue;
      const double area = FaceArea(poly, f);
      const Vec3 n = poly.planes[f.plane].normal();
      // Slivers the box cuts; the base on the table (it rests there).
      if (area < options.least_face_m2 || n.z() < -0.99) continue;
      std::vector<Vec3> corners;
      for (int v : f.loop) corners.push_back(poly.vertices[v]);
      json face = FaceToVerify(corners, n, area);
      if (!is_sensed[f.plane]) {
        face["reason"] = "no sensor measured it: the bounding box closes the model there";
        faces.push_back(face);
      } else {
        face["surface"] = survivor[g];
        face["reason"] = "measured once, not verified";
        unverified.push_back(face);
      }
    }
    // A surface measured once that the model has no face on (its corners merged, within their
    // uncertainty, into its neighbours'; or another estimate of the face bounds it): looked at
    // where it was measured, which verifies it or replaces it (random-convex-1008: two
    // estimates of one side 6 deg apart, neither with a face, and nothing asked of them).
    for (size_t g = 0; g < groups.size(); ++g) {
      if (status[g] != DescriptorStatus::kHypothesized || evidence.patches[g].size() < 3 ||
          groups[g].plane.normal.z() < -0.99)
        continue;
      const bool has_face = std::any_of(poly.faces.begin(), poly.faces.end(), [&](const auto& f) {
        return !f.is_hole && f.loop.size() >= 3 && group_of[f.plane] == static_cast<int>(g);
      });
      if (has_face) continue;
      const auto [corners, area] = patch_rectangle(static_cast<int>(g), 0);
      if (area < options.least_face_m2) continue;
      json face = FaceToVerify(corners, groups[g].plane.normal, area);
      face["surface"] = survivor[g];
      face["reason"] = "measured once, not verified, and the model has no face on it";
      unverified.push_back(std::move(face));
    }
    // Then the parts of measured faces that no measurement on them came near (a side
    // measured half-way up that the model carries down to the table, over an undercut; of a
    // concave model, the face of a cell the evidence filled, such as a T's bar end carried
    // over its stem's side), each face's largest such part. Of a concave object, a look at
    // such a part takes only what faces as the part does (range.view_faces): past the
    // object's arm it reads neighbours' faces too (build/bin/generality --kind concave
    // --noise-seeds 3: 87 -> 90 % exact, over 3 deg 5 -> 2, 26 -> 34 actions an object; held
    // out 81 -> 84 %; without that condition, 88 % and 9 over 3 deg).
    json unseen = json::array();
    for (size_t q = 0; q < poly.planes.size(); ++q) {
      const int g = group_of[q];
      if (g < 0 || poly.planes[q].normal().z() < -0.99) continue;
      std::vector<std::vector<Vec3>> measurements;
      for (int m : groups[g].members) {
        if (const Descriptor* p = s->Current(estimates[m].surface, "surface.points"))
          measurements.push_back(std::get<std::vector<Vec3>>(p->value));
      }
      const std::optional<UnseenPart> part =
          LargestUnseenPart(poly, static_cast<int>(q), measurements, options.coverage);
      if (!part) continue;
      json corners = json::array();
      for (const Vec3& c : part->corners) corners.push_back(Vec(c));
      unseen.push_back(
          {{"point", Vec(part->centre)},
           {"normal", Vec(poly.planes[q].normal())},
           {"area_m2", part->area_m2},
           {"corners", corners},
           {"surface", survivor[g]},
           {"part", true},
           {"reason", "part of the face no sensor measured: " +
                          std::to_string(std::lround(part->area_m2 * 1e6)) + " mm2 of its " +
                          std::to_string(std::lround(part->face_m2 * 1e6)) + " mm2"}});
    }
    // Then the faces across from a surface whose measured points have material in front of
    // them (where the beam came through): the model filled a cell nobody sensed the far side
    // of (a U's slot, with the other arm's top in the same cell for want of that arm's inner
    // wall). A look for a face facing back at the surface, a little in front of it, settles
    // it. Where a known wall already stands across (both of a slot's walls measured), what
    // nobody sensed is the slot's floor, below where the walls' readings with material in
    // front end (a deep notch's floor beyond the laser's window of a look at the top): a look
    // down between the walls, from their lowest such reading.
    json across = json::array();
    const auto push_across = [&](int g, const Vec3& normal, const std::vector<Vec3>& corners,
                                 double area, bool part, const std::string& what) {
      json face = FaceToVerify(corners, normal, area);
      face["part"] = part;
      face["across"] = survivor[g];
      face["reason"] = what;
      across.push_back(std::move(face));
    };
    std::set<std::pair<int, int>> floors;
    for (const modeler::BuriedFace& b : buried) {
      if (b.buried < options.least_buried_points || b.buried * 2 < b.points) continue;
      const int g = b.plane;
      const Vec3 n = groups[g].plane.normal;
      const Vec3 centre = patch_frame(g);
      const std::string why = std::to_string(b.buried) + " of surface " +
                              std::to_string(survivor[g]) + "'s " + std::to_string(b.points) +
                              " measured points have the model's material in front of them, " +
                              Mm(b.depth_m) + " deep";
      int facing = -1;
      for (size_t o = 0; o < groups.size(); ++o) {
        const double ahead = groups[o].plane.normal.dot(centre) - groups[o].plane.offset;
        if (groups[o].plane.normal.dot(-n) > std::cos(10 * M_PI / 180) && ahead > 0 &&
            ahead <= b.depth_m + 0.002)
          facing = static_cast<int>(o);
      }
      if (facing < 0) {
        if (n.z() > 0.5) continue;  // a floor: the laser does not look up at what is over it
        const auto [corners, area] =
            patch_rectangle(g, std::min(b.depth_m / 2, options.across_gap_m));
        push_across(g, -n, corners, area, true, "across from it: " + why);
        continue;
      }
      // The floor between two walls, once for the pair, below the lowest reading of either with
      // material in front.
      if (std::abs(n.z()) > 0.2 ||
          !floors.insert({std::min(g, facing), std::max(g, facing)}).second)
        continue;
      double lowest = b.lowest_z_m;
      for (const modeler::BuriedFace& other : buried) {
        if (other.plane == facing) lowest = std::min(lowest, other.lowest_z_m);
      }
      const Vec3 along = n.cross(Vec3::UnitZ()).normalized();
      const auto [a1, a2] = extent(g, centre, along);
      const auto [b1, b2] = extent(facing, centre, along);
      const double lo = std::max(a1, b1), hi = std::min(a2, b2);
      const double width = groups[facing].plane.normal.dot(centre) - groups[facing].plane.offset;
      if (hi - lo < 0.005 || width < 0.005) continue;
      Vec3 base = centre;
      base.z() = lowest;
      const Vec3 near_wall = 0.001 * n, far_wall = (width - 0.001) * n;
      push_across(
          g, Vec3::UnitZ(),
          {base + lo * along + near_wall, base + hi * along + near_wall,
           base + hi * along + far_wall, base + lo * along + far_wall},
          (hi - lo) * (width - 0.002), false,
          "the floor between it and surface " + std::to_string(survivor[facing]) + ": " + why);
    }
    for (json* list : {&faces, &unverified, &across, &unseen}) {
      std::stable_sort(list->begin(), list->end(), [](const json& a, const json& b) {
        return a["area_m2"].get<double>() > b["area_m2"].get<double>();
      });
    }
    for (json* list : {&unverified, &unseen, &across}) {
      for (json& f : *list) faces.push_back(std::move(f));
    }
    const std::string pending_text =
        json{{"vertices", requests}, {"surfaces", surfaces}, {"faces", faces}}.dump();
    const Descriptor* old_pending = s->Current(object, "object.verification");
    if (old_pending == nullptr || std::get<JsonText>(old_pending->value).text != pending_text ||
        out.requests_posted > 0) {
      batch.PostDescriptor(object, "object.verification", JsonText{pending_text},
                           Posted(DescriptorStatus::kHypothesized, old_pending));
    }
  }

  // 5. A contradiction after a contact: the object may have been pushed out of place.
  out.pose_doubt = PostPoseDoubt(*s, object, contradictions, &batch);

  // 3. The category.
  out.category = Category(*s, object, options, model ? &*model : nullptr, out.concave_evidence);
  const Descriptor* old_category = s->Current(object, "object.category");
  if (old_category == nullptr || std::get<std::string>(old_category->value) != out.category) {
    batch.PostDescriptor(object, "object.category", out.category,
                         Posted(DescriptorStatus::kHypothesized, old_category));
  }

  return out;
}

Result<Outcome> IntegrateObject(Blackboard& bb, SessionId session, EntityId object,
                                const Options& options) {
  const Snapshot s = bb.snapshot();
  const Entity* obj = s->entity(object);
  if (obj == nullptr || obj->kind != EntityKind::kObject) {
    return NotFound("integration: entity " + std::to_string(object) +
                    " is not an object on the "
                    "blackboard");
  }
  Result<ActionId> action = bb.BeginAction({session, kName, "none", object});
  if (!action.ok()) return action.status();
  ActionBatch batch;
  Outcome out = Integrate(*s, object, options, &batch);
  out.action = *action;
  Result<CommitReceipt> receipt = bb.Commit(*action, std::move(batch));
  if (!receipt.ok()) {
    // Never left running: the refusal is the action's failure.
    ActionBatch refused;
    refused.Fail(FailureKind::kRefused, "refused by the blackboard: " + receipt.status().message());
    if (Result<CommitReceipt> f = bb.Commit(*action, std::move(refused)); !f.ok())
      return f.status();
    return receipt.status();
  }
  return out;
}

}  // namespace aex::knowledge_sources::integration
