#include "daemon/sim_cell.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "geometry/angles.h"

namespace aex::daemon {

namespace {

using geometry::Vec3;
using nlohmann::json;

// The scene's objects as the truth a report compares with.
class SimTruth : public exploration::Truth {
 public:
  SimTruth(std::vector<drivers::sim::TruthObject> objects, const drivers::sim::World* world,
           const drivers::sim::Profiles* profiles)
      : objects_(std::move(objects)), world_(world), profiles_(profiles) {}

  std::optional<Vec3> FaceNormal(int index, const Vec3& normal) const override {
    std::optional<Vec3> best;
    double best_cos = std::cos(20 * M_PI / 180);
    for (const geometry::Plane& q : At(index).polyhedron.planes) {
      if (q.normal().dot(normal) > best_cos) best_cos = q.normal().dot(normal), best = q.normal();
    }
    return best;
  }

  std::string ForceSensorJson() const override {
    const double z = profiles_->sensor("force", "scale_z");
    return json{{"scale",
                 {profiles_->sensor("force", "scale_x") / z,
                  profiles_->sensor("force", "scale_y") / z, 1.0}},
                {"friction_mu", profiles_->sensor("force", "friction_mu")}}
        .dump();
  }

  std::vector<std::string> ids() const override {
    std::vector<std::string> out;
    for (const auto& t : objects_) out.push_back(t.id);
    return out;
  }

  std::optional<int> Nearest(const Vec3& p) const override {
    std::optional<int> best;
    double best_d = 1e9;
    for (size_t i = 0; i < objects_.size(); ++i) {
      const double d = (At(static_cast<int>(i)).centroid - p).head<2>().norm();
      if (d < best_d) best_d = d, best = static_cast<int>(i);
    }
    return best;
  }

  std::string CompareJson(int index, const std::string& object_json) const override {
    const drivers::sim::TruthObject truth = At(index);
    const json object = json::parse(object_json);
    const json& model = object["model"];
    json t = {{"id", truth.id},
              {"category", truth.category},
              {"features",
               {{"surfaces", truth.surfaces},
                {"vertices", truth.vertices},
                {"edges", truth.edges},
                {"parallel_pairs", truth.parallel_pairs}}}};
    if (!model.is_null()) t["errors"] = Errors(truth, model, index);
    // Pushed out of place during the exploration (a dislodge): compared where it is now.
    const Vec3 moved = world_->offset(index);
    if (moved.norm() > 0) t["moved_mm"] = {1000 * moved.x(), 1000 * moved.y(), 1000 * moved.z()};
    if (truth.compliant) t["stiffness_n_per_m"] = truth.stiffness_n_per_m;
    HapticAngles(truth.polyhedron, object["haptic_faces"], &t);
    const json& traced = object["features"]["haptic_edge_angles_deg"];
    if (t["features"].contains("haptic_edge_angles_deg") &&
        t["features"]["haptic_edge_angles_deg"].size() == traced.size() && !traced.empty()) {
      double worst = 0;
      for (size_t i = 0; i < traced.size(); ++i) {
        worst = std::max(worst, std::abs(traced[i].get<double>() -
                                         t["features"]["haptic_edge_angles_deg"][i].get<double>()));
      }
      t["errors"]["haptic_angle_deg_max"] = worst;
    }
    const json& imprint = object["imprint"];
    if (!imprint.is_null()) {
      // A thin object is a prism: its footprint is its volume over its height.
      const double area = truth.volume_m3 / std::max(1e-9, truth.polyhedron.Bounds().Size().z());
      t["footprint_m2"] = area;
      t["errors"]["imprint_area_rel"] = std::abs(imprint["area_m2"].get<double>() - area) / area;
    }
    return t.dump();
  }

 private:
  // Scene object `index` where it is now (an object dislodged during the exploration moved).
  drivers::sim::TruthObject At(int index) const {
    drivers::sim::TruthObject t = objects_.at(index);
    const Vec3 shift = world_->offset(index);
    if (shift.norm() == 0) return t;
    for (geometry::Plane& q : t.polyhedron.planes)
      q = *geometry::Plane::Create(q.normal(), q.offset() + q.normal().dot(shift));
    for (Vec3& v : t.polyhedron.vertices) v += shift;
    t.centroid += shift;
    return t;
  }

  // The true angle at each traced corner: of the face whose normal is nearest the traced
  // face's, at its corner nearest the traced one; and the largest differences.
  static void HapticAngles(const geometry::Polyhedron& p, const json& faces, json* t) {
    json angles = json::array();
    double worst_mm = 0;
    for (const json& f : faces) {
      const Vec3 n(f["normal"][0], f["normal"][1], f["normal"][2]);
      const geometry::PolyFace* face = nullptr;
      for (const geometry::PolyFace& g : p.faces) {
        if (face == nullptr ||
            p.planes[g.plane].normal().dot(n) > p.planes[face->plane].normal().dot(n))
          face = &g;
      }
      if (face == nullptr) return;
      const std::vector<int>& loop = face->loop;
      for (const json& c : f["corners"]) {
        const Vec3 x(c[0], c[1], c[2]);
        size_t k = 0;
        for (size_t j = 1; j < loop.size(); ++j) {
          if ((p.vertices[loop[j]] - x).norm() < (p.vertices[loop[k]] - x).norm()) k = j;
        }
        const Vec3& v = p.vertices[loop[k]];
        const Vec3& before = p.vertices[loop[(k + loop.size() - 1) % loop.size()]];
        const Vec3& after = p.vertices[loop[(k + 1) % loop.size()]];
        angles.push_back(geometry::Degrees(std::acos(
            std::clamp((before - v).normalized().dot((after - v).normalized()), -1.0, 1.0))));
        worst_mm = std::max(worst_mm, 1000 * (v - x).norm());
      }
    }
    (*t)["features"]["haptic_edge_angles_deg"] = angles;
    if (angles.empty()) return;
    (*t)["errors"]["haptic_corner_mm_max"] = worst_mm;
  }

  // Matched surfaces (normal angle), matched vertices (distance) and the volume overlap.
  json Errors(const drivers::sim::TruthObject& truth, const json& model, int index) const {
    double sum = 0, worst = 0;
    int n = 0;
    std::vector<geometry::Plane> planes;
    for (const json& p : model["planes"]) {
      const Vec3 normal(p["normal"][0], p["normal"][1], p["normal"][2]);
      Result<geometry::Plane> plane =
          geometry::Plane::Create(normal.normalized(), p["offset"].get<double>());
      if (!plane.ok()) continue;
      planes.push_back(*plane);
      if (p.value("status", "") == "bounding_box") continue;
      double best = 180;
      for (const geometry::Plane& q : truth.polyhedron.planes)
        best = std::min(best, geometry::Degrees(plane->AngleTo(q)));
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
    // Volume overlap by sampling the union of both boxes: the model is its boundary (a
    // concave one is no intersection of its planes' half-spaces), a point inside it when the
    // boundary winds around it (the solid angles of the faces' triangles sum to 4 pi); a model
    // without faces is its half-spaces.
    geometry::Box3 box = truth.polyhedron.Bounds();
    std::vector<Vec3> corners;
    for (const json& v : model["vertices"]) {
      corners.emplace_back(v[0], v[1], v[2]);
      box.Extend(corners.back());
    }
    std::vector<std::array<int, 3>> triangles;
    if (model.contains("faces") && model["faces"].is_array()) {
      for (const json& f : model["faces"]) {
        const json& loop = f.is_object() ? f["loop"] : f;
        for (size_t k = 1; k + 1 < loop.size(); ++k) {
          const std::array<int, 3> t{loop[0].get<int>(), loop[k].get<int>(),
                                     loop[k + 1].get<int>()};
          bool ok = true;
          for (int i : t) ok = ok && i >= 0 && i < static_cast<int>(corners.size());
          if (ok) triangles.push_back(t);
        }
      }
    }
    const auto inside = [&](const Vec3& x) {
      if (triangles.empty()) {
        bool in = !planes.empty();
        for (const geometry::Plane& p : planes) in = in && p.SignedDistance(x) <= 0;
        return in;
      }
      double solid = 0;  // van Oosterom and Strackee's triangle solid angle, summed
      for (const auto& t : triangles) {
        const Vec3 a = corners[t[0]] - x, b = corners[t[1]] - x, c = corners[t[2]] - x;
        const double la = a.norm(), lb = b.norm(), lc = c.norm();
        const double num = a.dot(b.cross(c));
        const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
        solid += 2 * std::atan2(num, den);
      }
      return std::abs(solid) > 2 * M_PI;
    };
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0, 1);
    int inter = 0, uni = 0;
    for (int i = 0; i < 20000; ++i) {
      const Vec3 x = box.min() + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(box.Size());
      const bool in_model = inside(x);
      int which = -1;
      const bool in_truth = world_->InsideObject(x, 0.0, &which) && which == index;
      inter += in_model && in_truth;
      uni += in_model || in_truth;
    }
    return {{"normal_deg_mean", n > 0 ? sum / n : 0.0},
            {"normal_deg_max", worst},
            {"vertex_mm_rms", m > 0 ? 1000 * std::sqrt(sq / m) : 0.0},
            {"volume_iou", uni > 0 ? static_cast<double>(inter) / uni : 0.0}};
  }

  std::vector<drivers::sim::TruthObject> objects_;
  const drivers::sim::World* world_;
  const drivers::sim::Profiles* profiles_;
};

}  // namespace

SimCell::~SimCell() = default;

Result<std::unique_ptr<SimCell>> SimCell::Open(const std::string& scene_path,
                                               const std::string& profiles_path) {
  Result<drivers::sim::ProfileKeys> keys = drivers::sim::LoadProfileKeys(profiles_path);
  if (!keys.ok()) return keys.status();
  Result<drivers::sim::Scene> scene = drivers::sim::LoadSceneFile(scene_path, *keys);
  if (!scene.ok()) return scene.status();
  Result<std::unique_ptr<drivers::sim::Workcell>> workcell =
      drivers::sim::Workcell::Open(*scene, profiles_path);
  if (!workcell.ok()) return workcell.status();
  std::unique_ptr<SimCell> cell(new SimCell());
  cell->workcell_ = std::move(*workcell);
  std::vector<drivers::sim::TruthObject> truths;
  for (const drivers::sim::SceneObject& o : cell->workcell_->scene.objects) {
    Result<drivers::sim::TruthObject> t = drivers::sim::GroundTruth(o);
    if (!t.ok()) return t.status();
    truths.push_back(std::move(*t));
  }
  cell->truth_ = std::make_unique<SimTruth>(std::move(truths), cell->workcell_->world.get(),
                                            &cell->workcell_->profiles);
  return cell;
}

knowledge_sources::Devices SimCell::devices() {
  drivers::sim::Workcell& w = *workcell_;
  return {w.arm.get(), w.camera.get(), w.laser.get(), w.pad.get(), w.wrist.get()};
}

}  // namespace aex::daemon
