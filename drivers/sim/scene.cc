#include "drivers/sim/scene.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "base/json_file.h"
#include "drivers/sim/profile_file.h"
#include "geometry/angles.h"
#include "geometry/polygon.h"
#include "geometry/polytope.h"
#include "geometry/union_boundary.h"

namespace aex::drivers::sim {

namespace {

using geometry::ConvexPolytope;
using geometry::Plane;
using geometry::Pose;
using nlohmann::json;

std::string Join(const std::set<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// Reads JSON values at a key path, turning every mistake into a message that names it.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  Status Error(const std::string& path, const std::string& what) const {
    return InvalidArgument(source_ + ": " + (path.empty() ? "" : path + ": ") + what);
  }

  Status Keys(const json& j, const std::string& path, const std::set<std::string>& required,
              const std::set<std::string>& optional) const {
    if (!j.is_object()) return Error(path, std::string("expected an object, got ") + j.type_name());
    for (const auto& k : required) {
      if (!j.contains(k)) return Error(path, "missing required key '" + k + "'");
    }
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!required.count(it.key()) && !optional.count(it.key())) {
        std::set<std::string> all = required;
        all.insert(optional.begin(), optional.end());
        return Error(Sub(path, it.key()), "unknown key; expected one of " + Join(all));
      }
    }
    return Status::Ok();
  }

  Result<double> Number(const json& j, const std::string& path, double lo, double hi) const {
    if (!j.is_number()) return Error(path, std::string("expected a number, got ") + j.type_name());
    const double v = j.get<double>();
    if (!std::isfinite(v) || v < lo || v > hi) {
      std::ostringstream s;
      s << "expected a number from " << lo << " to " << hi << ", got " << v;
      return Error(path, s.str());
    }
    return v;
  }

  Result<std::string> String(const json& j, const std::string& path) const {
    if (!j.is_string()) return Error(path, std::string("expected a string, got ") + j.type_name());
    return j.get<std::string>();
  }

  template <int N>
  Result<Eigen::Matrix<double, N, 1>> Vector(const json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != N) {
      return Error(path, "expected an array of " + std::to_string(N) + " numbers, got " + j.dump());
    }
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) {
      Result<double> x = Number(j[i], path + "[" + std::to_string(i) + "]", -1e6, 1e6);
      if (!x.ok()) return x.status();
      v[i] = *x;
    }
    return v;
  }

  static std::string Sub(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string At(const std::string& path, size_t i) {
    return path + "[" + std::to_string(i) + "]";
  }

 private:
  std::string source_;
};

Result<Pose> ReadPose(const Reader& r, const json& j, const std::string& path) {
  AEX_RETURN_IF_ERROR(r.Keys(j, path, {"position", "rpy_deg"}, {}));
  auto p = r.Vector<3>(j["position"], Reader::Sub(path, "position"));
  if (!p.ok()) return p.status();
  auto a = r.Vector<3>(j["rpy_deg"], Reader::Sub(path, "rpy_deg"));
  if (!a.ok()) return a.status();
  return Pose::FromRpy(*p, geometry::Radians((*a)[0]), geometry::Radians((*a)[1]),
                       geometry::Radians((*a)[2]));
}

Result<Shape> ReadShape(const Reader& r, const json& j, const std::string& path) {
  if (!j.is_object() || !j.contains("type")) {
    return r.Error(path,
                   "expected a shape object with a 'type' (box, prism, convex, halfspaces, union)");
  }
  Result<std::string> type = r.String(j["type"], Reader::Sub(path, "type"));
  if (!type.ok()) return type.status();
  Shape s;
  if (*type == "box") {
    AEX_RETURN_IF_ERROR(r.Keys(j, path, {"type", "size"}, {}));
    auto size = r.Vector<3>(j["size"], Reader::Sub(path, "size"));
    if (!size.ok()) return size.status();
    if (size->minCoeff() <= 0)
      return r.Error(Reader::Sub(path, "size"), "expected three positive sizes");
    s.type = Shape::Type::kBox;
    s.size = *size;
  } else if (*type == "prism") {
    AEX_RETURN_IF_ERROR(r.Keys(j, path, {"type", "polygon", "height"}, {}));
    const std::string pp = Reader::Sub(path, "polygon");
    if (!j["polygon"].is_array() || j["polygon"].size() < 3) {
      return r.Error(pp, "expected an array of three or more [x, y] points");
    }
    if (j["polygon"].size() > SceneLimits::kPolygonPoints) {
      return r.Error(pp, std::to_string(j["polygon"].size()) +
                             " points; a prism's polygon may have at most " +
                             std::to_string(SceneLimits::kPolygonPoints));
    }
    for (size_t i = 0; i < j["polygon"].size(); ++i) {
      auto v = r.Vector<2>(j["polygon"][i], Reader::At(pp, i));
      if (!v.ok()) return v.status();
      s.polygon.push_back(*v);
    }
    const geometry::Polygon2 poly(s.polygon);
    if (!poly.IsSimple())
      return r.Error(pp, "the polygon crosses itself or is degenerate; expected a simple polygon");
    if (!poly.IsCounterClockwise())
      return r.Error(pp, "the polygon runs clockwise; expected counter-clockwise");
    auto h = r.Number(j["height"], Reader::Sub(path, "height"), 1e-6, 10);
    if (!h.ok()) return h.status();
    s.type = Shape::Type::kPrism;
    s.height = *h;
  } else if (*type == "convex") {
    AEX_RETURN_IF_ERROR(r.Keys(j, path, {"type", "vertices"}, {}));
    const std::string vp = Reader::Sub(path, "vertices");
    if (!j["vertices"].is_array() || j["vertices"].size() < 4) {
      return r.Error(vp, "expected an array of four or more [x, y, z] points");
    }
    if (j["vertices"].size() > SceneLimits::kConvexVertices) {
      return r.Error(vp, std::to_string(j["vertices"].size()) +
                             " points; a convex shape may have at most " +
                             std::to_string(SceneLimits::kConvexVertices));
    }
    for (size_t i = 0; i < j["vertices"].size(); ++i) {
      auto v = r.Vector<3>(j["vertices"][i], Reader::At(vp, i));
      if (!v.ok()) return v.status();
      s.vertices.push_back(*v);
    }
    s.type = Shape::Type::kConvex;
  } else if (*type == "halfspaces") {
    AEX_RETURN_IF_ERROR(r.Keys(j, path, {"type", "planes"}, {}));
    const std::string pp = Reader::Sub(path, "planes");
    if (!j["planes"].is_array() || j["planes"].size() < 4) {
      return r.Error(pp, "expected an array of four or more [nx, ny, nz, d] planes");
    }
    if (j["planes"].size() > SceneLimits::kPlanes) {
      return r.Error(pp, std::to_string(j["planes"].size()) +
                             " planes; a halfspaces shape may have at most " +
                             std::to_string(SceneLimits::kPlanes));
    }
    for (size_t i = 0; i < j["planes"].size(); ++i) {
      auto v = r.Vector<4>(j["planes"][i], Reader::At(pp, i));
      if (!v.ok()) return v.status();
      auto plane = Plane::Create(v->head<3>(), (*v)[3]);
      if (!plane.ok()) return r.Error(Reader::At(pp, i), plane.status().message());
      s.planes.push_back(*plane);
    }
    s.type = Shape::Type::kHalfspaces;
  } else if (*type == "union") {
    AEX_RETURN_IF_ERROR(r.Keys(j, path, {"type", "parts"}, {}));
    const std::string pp = Reader::Sub(path, "parts");
    if (!j["parts"].is_array() || j["parts"].empty())
      return r.Error(pp, "expected a non-empty array of shapes");
    for (size_t i = 0; i < j["parts"].size(); ++i) {
      json part = j["parts"][i];
      Pose pose;
      if (part.is_object() && part.contains("pose")) {
        auto p = ReadPose(r, part["pose"], Reader::Sub(Reader::At(pp, i), "pose"));
        if (!p.ok()) return p.status();
        pose = *p;
        part.erase("pose");
      }
      auto sub = ReadShape(r, part, Reader::At(pp, i));
      if (!sub.ok()) return sub.status();
      s.parts.push_back(std::move(sub).value());
      s.part_poses.push_back(pose);
    }
    s.type = Shape::Type::kUnion;
  } else {
    return r.Error(
        Reader::Sub(path, "type"),
        "unknown shape type '" + *type + "'; expected box, prism, convex, halfspaces or union");
  }
  return s;
}

// The shapes a shape is the union of (itself when it is no union).
size_t Leaves(const Shape& s) {
  if (s.type != Shape::Type::kUnion) return 1;
  size_t n = 0;
  for (const Shape& p : s.parts) n += Leaves(p);
  return n;
}

// The hull's planes of a few points, by brute force (fine for the dozens of a scene).
std::vector<Plane> HullPlanes(const std::vector<Vec3>& pts) {
  std::vector<Plane> planes;
  double scale = 0;
  for (const Vec3& p : pts) scale = std::max(scale, p.norm());
  const double eps = 1e-9 * (scale + 1);
  for (size_t i = 0; i < pts.size(); ++i) {
    for (size_t j = i + 1; j < pts.size(); ++j) {
      for (size_t k = j + 1; k < pts.size(); ++k) {
        Vec3 n = (pts[j] - pts[i]).cross(pts[k] - pts[i]);
        if (n.norm() < 1e-12) continue;
        n.normalize();
        int above = 0, below = 0;
        for (const Vec3& p : pts) {
          const double s = n.dot(p - pts[i]);
          above += s > eps;
          below += s < -eps;
        }
        if (above && below) continue;
        if (above) n = -n;
        const Plane plane = *Plane::FromPointNormal(pts[i], n);
        bool dup = false;
        for (const Plane& q : planes)
          dup |= q.normal().dot(n) > 1 - 1e-9 && std::abs(q.offset() - plane.offset()) < eps;
        if (!dup) planes.push_back(plane);
      }
    }
  }
  return planes;
}

// The convex cells of a shape, in the frame of `pose`'s parent.
Status Cells(const Shape& s, const Pose& pose, const std::string& path,
             std::vector<ConvexPolytope>* out) {
  const geometry::Box3 huge(Vec3::Constant(-100), Vec3::Constant(100));
  auto cell = [&](const std::vector<Plane>& local, bool check_bounded) -> Status {
    ConvexPolytope p = ConvexPolytope::FromBox(huge);
    for (size_t i = 0; i < local.size(); ++i)
      p.Clip(local[i].Transformed(pose), static_cast<int>(i), 1e-12);
    p.Compact();
    if (p.empty() || p.Volume() < 1e-15) {
      return InvalidArgument(path + ": the shape has no volume (its half-spaces do not overlap)");
    }
    if (check_bounded && p.TouchesBox()) {
      return InvalidArgument(
          path + ": the half-spaces leave the shape unbounded; expected them to enclose a solid");
    }
    out->push_back(std::move(p));
    return Status::Ok();
  };
  switch (s.type) {
    case Shape::Type::kBox: {
      const Vec3 h = s.size / 2;
      return cell({*Plane::Create({-1, 0, 0}, h.x()), *Plane::Create({1, 0, 0}, h.x()),
                   *Plane::Create({0, -1, 0}, h.y()), *Plane::Create({0, 1, 0}, h.y()),
                   *Plane::Create({0, 0, -1}, 0), *Plane::Create({0, 0, 1}, s.size.z())},
                  false);
    }
    case Shape::Type::kPrism: {
      const geometry::Polygon2 poly(s.polygon);
      auto prism = [&](const std::vector<Vec2>& outline) {
        std::vector<Plane> planes = {*Plane::Create({0, 0, -1}, 0),
                                     *Plane::Create({0, 0, 1}, s.height)};
        for (size_t i = 0; i < outline.size(); ++i) {
          const Vec2 a = outline[i], b = outline[(i + 1) % outline.size()];
          planes.push_back(*Plane::FromPointNormal(Vec3(a.x(), a.y(), 0),
                                                   Vec3(b.y() - a.y(), a.x() - b.x(), 0)));
        }
        return cell(planes, false);
      };
      if (poly.IsConvex()) return prism(s.polygon);
      const auto triangles = poly.Triangulate();
      if (triangles.empty())
        return InvalidArgument(path +
                               ".polygon: cannot be split into triangles (collinear points?)");
      for (const auto& t : triangles) {
        AEX_RETURN_IF_ERROR(prism({s.polygon[t[0]], s.polygon[t[1]], s.polygon[t[2]]}));
      }
      return Status::Ok();
    }
    case Shape::Type::kConvex: {
      const std::vector<Plane> planes = HullPlanes(s.vertices);
      if (planes.size() < 4)
        return InvalidArgument(path + ".vertices: the points are coplanar; expected a solid");
      return cell(planes, false);
    }
    case Shape::Type::kHalfspaces:
      return cell(s.planes, true);
    case Shape::Type::kUnion:
      for (size_t i = 0; i < s.parts.size(); ++i) {
        AEX_RETURN_IF_ERROR(Cells(s.parts[i], pose * s.part_poses[i],
                                  path + ".parts[" + std::to_string(i) + "]", out));
      }
      return Status::Ok();
  }
  return Status::Ok();
}

Result<TruthObject> Truth(const SceneObject& o, const std::string& path,
                          std::vector<ConvexPolytope>* cells) {
  AEX_RETURN_IF_ERROR(Cells(o.shape, o.pose, path + ".shape", cells));
  Result<geometry::Polyhedron> p = geometry::UnionBoundary(*cells, 1e-9);
  if (!p.ok()) return p.status().WithContext(path);
  TruthObject t;
  t.id = o.id;
  t.compliant = o.compliant;
  t.stiffness_n_per_m = o.compliant ? o.stiffness_n_per_m : 0;
  t.polyhedron = std::move(p).value();
  t.surfaces = static_cast<int>(t.polyhedron.SurfacePlanes().size());
  t.vertices = t.polyhedron.UsedVertexCount();
  t.edges = static_cast<int>(t.polyhedron.Edges().size());
  t.parallel_pairs = t.polyhedron.ParallelPairs();
  // Volume and centroid from signed tetrahedra over fan triangles of each loop.
  double v6 = 0;
  Vec3 moment = Vec3::Zero();
  for (const auto& f : t.polyhedron.faces) {
    const auto& x = t.polyhedron.vertices;
    for (size_t i = 1; i + 1 < f.loop.size(); ++i) {
      const Vec3 &a = x[f.loop[0]], &b = x[f.loop[i]], &c = x[f.loop[i + 1]];
      const double w = a.dot(b.cross(c));
      v6 += w;
      moment += w * (a + b + c) / 4.0;
    }
  }
  t.volume_m3 = v6 / 6.0;
  t.centroid = v6 != 0 ? Vec3(moment / v6) : Vec3(Vec3::Zero());
  // The category the reference's exploration gives it: compliant by its material, thin by its
  // height (under 6 mm), concave where a vertex lies outside the plane of a face.
  bool convex = true;
  for (const geometry::PolyFace& f : t.polyhedron.faces) {
    for (const Vec3& v : t.polyhedron.vertices)
      convex = convex && t.polyhedron.planes[f.plane].SignedDistance(v) < 1e-7;
  }
  t.category = o.compliant                                       ? "compliant"
               : t.polyhedron.Bounds().Size().z() < kThinHeightM ? "thin"
               : convex                                          ? "convex"
                                                                 : "concave";
  return t;
}

// Positive volume shared by two sets of convex cells.
bool Overlap(const std::vector<ConvexPolytope>& a, const std::vector<ConvexPolytope>& b) {
  for (const auto& ca : a) {
    for (const auto& cb : b) {
      if (!ca.Bounds().Intersects(cb.Bounds())) continue;
      ConvexPolytope x = ca;
      for (const auto& f : cb.faces()) {
        if (!f.loop.empty()) x.Clip(f.plane, 0, 1e-12);
      }
      x.Compact();
      if (!x.empty() && x.Volume() > 1e-10) return true;
    }
  }
  return false;
}

}  // namespace

Result<TruthObject> GroundTruth(const SceneObject& object) {
  std::vector<ConvexPolytope> cells;
  return Truth(object, "object " + object.id, &cells);
}

Result<std::vector<std::vector<geometry::Plane>>> ConvexCells(const SceneObject& object) {
  std::vector<ConvexPolytope> cells;
  AEX_RETURN_IF_ERROR(Cells(object.shape, object.pose, "object " + object.id + ".shape", &cells));
  std::vector<std::vector<geometry::Plane>> out;
  for (const auto& c : cells) {
    std::vector<geometry::Plane> planes;
    for (const auto& f : c.faces()) {
      if (!f.loop.empty()) planes.push_back(f.plane);
    }
    out.push_back(std::move(planes));
  }
  return out;
}

Result<Scene> SceneFromJson(json j, const std::string& source, const ProfileKeys& keys);

const std::map<std::string, ProfileRange>& ProfileRanges() {
  static const std::map<std::string, ProfileRange> ranges = [] {
    std::map<std::string, ProfileRange> r;
    const auto add = [&r](const std::string& key, double min, double max, bool integer = false) {
      r[key] = ProfileRange{min, max, integer};
    };
    for (const char* axis : {"x", "y", "z"})
      add(std::string("robot.shoulder_") + axis + "_m", -5, 5);
    add("robot.reach_min_m", 0, 5);
    add("robot.reach_max_m", 0.05, 5);
    add("robot.max_tilt_deg", 0, 90);
    add("robot.repeatability_m", 0, 0.01);
    add("robot.speed_m_s", 0.001, 5);
    add("robot.settle_s", 0, 60);
    add("robot.tool_radius_m", 0.001, 0.2);
    add("sensors.vision.width_px", 16, 8192, true);
    add("sensors.vision.height_px", 16, 8192, true);
    add("sensors.vision.focal_px", 10, 1e5);
    add("sensors.vision.height_above_table_m", 0.05, 5);
    add("sensors.vision.grey_noise", 0, 64);
    add("sensors.vision.shadows", 0, 1);
    add("sensors.range.standoff_m", 0.001, 1);
    add("sensors.range.measuring_range_m", 0.001, 2);
    add("sensors.range.noise_m", 0, 0.01);
    add("sensors.range.bias_m", -0.01, 0.01);
    add("sensors.range.quantisation_m", 0, 0.01);
    add("sensors.range.max_incidence_deg", 0, 89);
    add("sensors.range.dropout", 0, 1);
    add("sensors.range.edge_zone_m", 0, 0.01);
    add("sensors.range.sample_time_s", 1e-4, 10);
    add("sensors.force.noise_n", 0, 10);
    add("sensors.force.noise_nm", 0, 1);
    for (const char* axis : {"x", "y", "z"})
      add(std::string("sensors.force.scale_") + axis, 0.1, 10);
    add("sensors.force.friction_mu", 0, 2);
    add("sensors.force.sample_time_s", 1e-4, 10);
    add("sensors.tactile.rows", 1, 256, true);
    add("sensors.tactile.cols", 1, 256, true);
    add("sensors.tactile.pitch_m", 1e-4, 0.05);
    add("sensors.tactile.full_scale_depth_m", 1e-5, 0.01);
    add("sensors.tactile.noise", 0, 1);
    add("sensors.tactile.crosstalk", 0, 1);
    add("sensors.tactile.dead_fraction", 0, 1);
    add("sensors.tactile.press_time_s", 0.01, 60);
    for (const char* sensor : {"vision", "range", "force", "tactile"}) {
      add(std::string("sensors.") + sensor + ".calibration_m", 0, 0.05);
      add(std::string("sensors.") + sensor + ".calibration_deg", 0, 10);
    }
    return r;
  }();
  return ranges;
}

// `value` at `key` ("robot.speed_m_s") within its sane range; `where` prefixes the message.
Status CheckProfileValue(const std::string& where, const std::string& key, const json& value) {
  const auto& ranges = ProfileRanges();
  const auto range = ranges.find(key);
  if (range == ranges.end()) {
    return InvalidArgument(where + key + ": no such profile setting in the simulator");
  }
  const ProfileRange& r = range->second;
  if (!value.is_number()) {
    return InvalidArgument(where + key + ": expected a number, got " +
                           std::string(value.type_name()) + " " + Shown(value));
  }
  const double x = value.get<double>();
  std::ostringstream expected;
  expected << (r.integer ? "an integer" : "a number") << " from " << r.min << " to " << r.max;
  if (!std::isfinite(x) || x < r.min || x > r.max || (r.integer && x != std::floor(x))) {
    return InvalidArgument(where + key + ": expected " + expected.str() + ", got " + Shown(value));
  }
  return Status::Ok();
}

Result<json> ReadProfiles(const std::string& path) {
  Result<json> j = ReadJsonFile(path, "sensor profiles file");
  if (!j.ok()) return j.status();
  if (!j->is_object() || !j->contains("robot") || !j->contains("sensors") ||
      !(*j)["robot"].is_object() || !(*j)["sensors"].is_object()) {
    return InvalidArgument(path +
                           ": expected a JSON object with the objects 'robot' and 'sensors'");
  }
  for (auto s = (*j)["sensors"].begin(); s != (*j)["sensors"].end(); ++s) {
    if (!s->is_object()) {
      return InvalidArgument(path + ": sensors." + s.key() +
                             ": expected an object of profile keys, got " +
                             std::string(s->type_name()));
    }
  }
  // Every setting there in its range, and every one the simulator reads there.
  std::set<std::string> present;
  const auto check = [&](const json& section, const std::string& prefix) -> Status {
    for (auto it = section.begin(); it != section.end(); ++it) {
      if (it.key() == "about") continue;
      AEX_RETURN_IF_ERROR(CheckProfileValue(path + ": ", prefix + it.key(), *it));
      present.insert(prefix + it.key());
    }
    return Status::Ok();
  };
  AEX_RETURN_IF_ERROR(check((*j)["robot"], "robot."));
  for (auto s = (*j)["sensors"].begin(); s != (*j)["sensors"].end(); ++s) {
    AEX_RETURN_IF_ERROR(check(*s, "sensors." + s.key() + "."));
  }
  for (const auto& [key, unused] : ProfileRanges()) {
    if (!present.count(key)) return InvalidArgument(path + ": missing setting '" + key + "'");
  }
  return j;
}

Result<ProfileKeys> LoadProfileKeys(const std::string& path) {
  Result<json> read = ReadProfiles(path);
  if (!read.ok()) return read.status();
  const json& j = *read;
  ProfileKeys keys;
  for (auto it = j["robot"].begin(); it != j["robot"].end(); ++it) {
    if (it.key() != "about") keys.robot.insert(it.key());
  }
  for (auto s = j["sensors"].begin(); s != j["sensors"].end(); ++s) {
    for (auto it = s->begin(); it != s->end(); ++it) {
      if (it.key() != "about") keys.sensors[s.key()].insert(it.key());
    }
  }
  keys.ranges = ProfileRanges();
  return keys;
}

Result<Scene> LoadSceneFile(const std::string& path, const ProfileKeys& keys) {
  Result<json> j = ReadJsonFile(path, "scene file");
  if (!j.ok()) return j.status();
  return SceneFromJson(*j, path, keys);
}

Result<Scene> ParseScene(std::string_view text, const std::string& source,
                         const ProfileKeys& keys) {
  Result<json> j = ParseJsonText(source, std::string(text));
  if (!j.ok()) return j.status();
  return SceneFromJson(*j, source, keys);
}

Result<Scene> SceneFromJson(json j, const std::string& source, const ProfileKeys& keys) {
  const Reader r(source);
  AEX_RETURN_IF_ERROR(r.Keys(j, "", {"format", "name", "workspace", "objects"},
                             {"description", "lighting", "robot", "sensors", "faults", "seed"}));
  if (j["format"] != "aex-scene/1") return r.Error("format", "expected \"aex-scene/1\"");
  Scene scene;
  auto name = r.String(j["name"], "name");
  if (!name.ok()) return name.status();
  scene.name = *name;
  if (j.contains("description")) {
    auto d = r.String(j["description"], "description");
    if (!d.ok()) return d.status();
    scene.description = *d;
  }
  AEX_RETURN_IF_ERROR(r.Keys(j["workspace"], "workspace", {"min", "max"}, {}));
  auto lo = r.Vector<3>(j["workspace"]["min"], "workspace.min");
  if (!lo.ok()) return lo.status();
  auto hi = r.Vector<3>(j["workspace"]["max"], "workspace.max");
  if (!hi.ok()) return hi.status();
  if (((*hi - *lo).array() <= 0).any())
    return r.Error("workspace", "expected min < max on every axis");
  if ((*hi - *lo).maxCoeff() > SceneLimits::kWorkspaceSide_m) {
    return r.Error("workspace", "a side of " + std::to_string((*hi - *lo).maxCoeff()) +
                                    " m; a workcell's is at most " +
                                    std::to_string(SceneLimits::kWorkspaceSide_m) + " m");
  }
  scene.workspace = geometry::Box3(*lo, *hi);
  if (j.contains("lighting")) {
    auto l = r.Number(j["lighting"], "lighting", 0, 1);
    if (!l.ok()) return l.status();
    scene.lighting = *l;
  }
  if (j.contains("seed")) {
    if (!j["seed"].is_number_integer() || j["seed"].get<int64_t>() < 0) {
      return r.Error("seed", "expected a non-negative integer");
    }
    scene.seed = j["seed"].get<uint64_t>();
  }
  if (!j["objects"].is_array())
    return r.Error("objects", "expected an array of objects (it may be empty)");
  if (j["objects"].size() > SceneLimits::kObjects) {
    return r.Error("objects", std::to_string(j["objects"].size()) +
                                  " objects; a scene may have at most " +
                                  std::to_string(SceneLimits::kObjects));
  }
  std::vector<std::vector<ConvexPolytope>> cells;
  for (size_t i = 0; i < j["objects"].size(); ++i) {
    const std::string path = Reader::At("objects", i);
    const json& o = j["objects"][i];
    AEX_RETURN_IF_ERROR(
        r.Keys(o, path, {"id", "shape", "pose"}, {"material", "stiffness_n_per_m", "albedo"}));
    SceneObject obj;
    auto id = r.String(o["id"], path + ".id");
    if (!id.ok()) return id.status();
    if (id->empty()) return r.Error(path + ".id", "expected a non-empty id");
    for (const auto& other : scene.objects) {
      if (other.id == *id)
        return r.Error(path + ".id", "'" + *id + "' is used twice; ids must be unique");
    }
    obj.id = *id;
    if (o.contains("material")) {
      auto m = r.String(o["material"], path + ".material");
      if (!m.ok()) return m.status();
      if (*m != "rigid" && *m != "compliant") {
        return r.Error(path + ".material",
                       "expected \"rigid\" or \"compliant\", got \"" + *m + "\"");
      }
      obj.compliant = *m == "compliant";
    }
    if (o.contains("stiffness_n_per_m")) {
      if (!obj.compliant)
        return r.Error(path + ".stiffness_n_per_m", "only a compliant object has a stiffness");
      auto k = r.Number(o["stiffness_n_per_m"], path + ".stiffness_n_per_m", 1e-3, 1e9);
      if (!k.ok()) return k.status();
      obj.stiffness_n_per_m = *k;
    }
    if (o.contains("albedo")) {
      auto a = r.Number(o["albedo"], path + ".albedo", 0, 1);
      if (!a.ok()) return a.status();
      obj.albedo = *a;
    }
    auto shape = ReadShape(r, o["shape"], path + ".shape");
    if (!shape.ok()) return shape.status();
    if (const size_t leaves = Leaves(*shape); leaves > SceneLimits::kParts) {
      return r.Error(path + ".shape", std::to_string(leaves) +
                                          " parts; an object may be the union of at most " +
                                          std::to_string(SceneLimits::kParts));
    }
    obj.shape = std::move(shape).value();
    auto pose = ReadPose(r, o["pose"], path + ".pose");
    if (!pose.ok()) return pose.status();
    obj.pose = *pose;
    if (!scene.workspace.Inflated(0.5).Contains(pose->translation())) {
      const Vec3 x = pose->translation();
      std::ostringstream m;
      m << "(" << x.x() << ", " << x.y() << ", " << x.z()
        << ") is more than 0.5 m outside the workspace; "
        << "expected the object in it (workspace.min to workspace.max)";
      return r.Error(path + ".pose.position", m.str());
    }

    std::vector<ConvexPolytope> mine;
    Result<TruthObject> truth = Truth(obj, path, &mine);
    if (!truth.ok()) return r.Error("", truth.status().message());
    const geometry::Box3 b = truth->polyhedron.Bounds();
    const double table = scene.workspace.min().z();
    if (b.min().z() < table - 1e-4) {
      return r.Error(path, "sinks " + std::to_string((table - b.min().z()) * 1000) +
                               " mm into the table; expected its lowest point on the table (z = " +
                               std::to_string(table) + ")");
    }
    if (b.min().z() > table + 1e-3) {
      return r.Error(path, "does not rest on the table: its lowest point is " +
                               std::to_string((b.min().z() - table) * 1000) + " mm above it");
    }
    if (!scene.workspace.Inflated(1e-3).Contains(b.min()) ||
        !scene.workspace.Inflated(1e-3).Contains(b.max())) {
      return r.Error(path, "reaches outside the workspace");
    }
    for (size_t k = 0; k < cells.size(); ++k) {
      if (Overlap(mine, cells[k])) {
        return r.Error(path, "overlaps objects[" + std::to_string(k) + "] (" + scene.objects[k].id +
                                 "); expected objects apart from each other");
      }
    }
    cells.push_back(std::move(mine));
    scene.objects.push_back(std::move(obj));
  }
  if (j.contains("robot")) {
    AEX_RETURN_IF_ERROR(r.Keys(j["robot"], "robot", {}, keys.robot));
    for (auto it = j["robot"].begin(); it != j["robot"].end(); ++it) {
      AEX_RETURN_IF_ERROR(CheckProfileValue(source + ": ", "robot." + it.key(), *it));
      scene.robot[it.key()] = it->get<double>();
    }
  }
  if (j.contains("sensors")) {
    std::set<std::string> names;
    for (const auto& [n, unused] : keys.sensors) names.insert(n);
    AEX_RETURN_IF_ERROR(r.Keys(j["sensors"], "sensors", {}, names));
    for (auto s = j["sensors"].begin(); s != j["sensors"].end(); ++s) {
      const std::string path = "sensors." + s.key();
      AEX_RETURN_IF_ERROR(r.Keys(*s, path, {}, keys.sensors.at(s.key())));
      for (auto it = s->begin(); it != s->end(); ++it) {
        AEX_RETURN_IF_ERROR(CheckProfileValue(source + ": ", path + "." + it.key(), *it));
        scene.sensors[s.key()][it.key()] = it->get<double>();
      }
    }
  }
  if (j.contains("faults")) {
    if (!j["faults"].is_array()) return r.Error("faults", "expected an array of faults");
    std::set<std::string> sensors;
    for (const auto& [n, unused] : keys.sensors) sensors.insert(n);
    for (size_t i = 0; i < j["faults"].size(); ++i) {
      const std::string path = Reader::At("faults", i);
      const json& f = j["faults"][i];
      if (!f.is_object() || !f.contains("mode"))
        return r.Error(path, "expected an object with a 'mode'");
      Fault fault;
      auto mode = r.String(f["mode"], path + ".mode");
      if (!mode.ok()) return mode.status();
      fault.mode = *mode;
      auto sensor = [&]() -> Status {
        auto s = r.String(f["sensor"], path + ".sensor");
        if (!s.ok()) return s.status();
        if (!sensors.count(*s))
          return r.Error(path + ".sensor",
                         "unknown sensor '" + *s + "'; expected one of " + Join(sensors));
        fault.sensor = *s;
        return Status::Ok();
      };
      if (fault.mode == "unavailable") {
        AEX_RETURN_IF_ERROR(r.Keys(f, path, {"sensor", "mode"}, {}));
        AEX_RETURN_IF_ERROR(sensor());
      } else if (fault.mode == "fails_after") {
        AEX_RETURN_IF_ERROR(r.Keys(f, path, {"sensor", "mode", "actions"}, {}));
        AEX_RETURN_IF_ERROR(sensor());
        if (!f["actions"].is_number_integer() || f["actions"].get<int64_t>() < 0) {
          return r.Error(path + ".actions", "expected a whole number of uses >= 0");
        }
        fault.actions = f["actions"].get<int>();
      } else if (fault.mode == "dropout" || fault.mode == "timeout") {
        AEX_RETURN_IF_ERROR(r.Keys(f, path, {"sensor", "mode", "probability"}, {}));
        AEX_RETURN_IF_ERROR(sensor());
        auto p = r.Number(f["probability"], path + ".probability", 0, 1);
        if (!p.ok()) return p.status();
        fault.probability = *p;
      } else if (fault.mode == "dead_taxels") {
        AEX_RETURN_IF_ERROR(r.Keys(f, path, {"sensor", "mode", "fraction"}, {}));
        AEX_RETURN_IF_ERROR(sensor());
        if (fault.sensor != "tactile")
          return r.Error(path + ".sensor", "dead_taxels applies to \"tactile\" only");
        auto p = r.Number(f["fraction"], path + ".fraction", 0, 1);
        if (!p.ok()) return p.status();
        fault.fraction = *p;
      } else if (fault.mode == "dislodge") {
        AEX_RETURN_IF_ERROR(r.Keys(f, path, {"object", "mode", "force_n", "shift_m"}, {}));
        auto o = r.String(f["object"], path + ".object");
        if (!o.ok()) return o.status();
        const bool known = std::any_of(scene.objects.begin(), scene.objects.end(),
                                       [&](const SceneObject& x) { return x.id == *o; });
        if (!known) return r.Error(path + ".object", "no object has the id '" + *o + "'");
        fault.object = *o;
        auto force = r.Number(f["force_n"], path + ".force_n", 0, 1e5);
        if (!force.ok()) return force.status();
        fault.force_n = *force;
        auto shift = r.Vector<3>(f["shift_m"], path + ".shift_m");
        if (!shift.ok()) return shift.status();
        if (std::abs((*shift)[2]) > 1e-12)
          return r.Error(path + ".shift_m", "expected [dx, dy, 0]: objects slide on the table");
        fault.shift_m = *shift;
      } else {
        return r.Error(
            path + ".mode",
            "unknown fault mode '" + fault.mode +
                "'; expected unavailable, fails_after, dropout, timeout, dead_taxels or dislodge");
      }
      scene.faults.push_back(std::move(fault));
    }
  }
  return scene;
}

}  // namespace aex::drivers::sim
