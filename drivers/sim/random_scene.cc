#include "drivers/sim/random_scene.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "geometry/angles.h"
#include "geometry/polygon.h"

namespace aex::drivers::sim {

namespace {

using geometry::Degrees;
using geometry::Radians;
using nlohmann::json;

constexpr double kMinSize = 0.015, kMaxSize = 0.120;  // along each axis of an object
constexpr double kMinFace = 0.015;                    // across a face
constexpr double kMinEdge = 0.010;
constexpr double kMinAngleDeg = 25;  // between faces that meet, and of the sharpest edge
constexpr double kMinGap = 0.010;    // between objects
constexpr double kTable = 0.305, kMargin = 0.005;

class Rng {
 public:
  explicit Rng(uint64_t seed) : g_(seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull) {}
  double Uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(g_); }
  // Log-uniform: as many plates as towers.
  double Size(double a, double b) { return std::exp(Uniform(std::log(a), std::log(b))); }
  int Int(int a, int b) { return std::uniform_int_distribution<int>(a, b)(g_); }
  bool Chance(double p) { return Uniform(0, 1) < p; }

 private:
  std::mt19937_64 g_;
};

json V(double x, double y, double z) { return json::array({x, y, z}); }

json Pose(double x, double y, double z, double yaw_deg = 0) {
  return {{"position", V(x, y, z)}, {"rpy_deg", V(0, 0, yaw_deg)}};
}

// The width of a face: the least, over its hull's edges, of how far the face reaches from the
// edge's line.
double FaceWidth(const std::vector<Vec3>& points, const Vec3& normal) {
  const auto [u, v] = geometry::PlaneBasis(normal);
  std::vector<Vec2> flat;
  for (const Vec3& p : points) flat.emplace_back(p.dot(u), p.dot(v));
  const std::vector<Vec2> hull = geometry::ConvexHull(flat);
  double width = 1e9;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Vec2 a = hull[i], e = (hull[(i + 1) % hull.size()] - a).normalized();
    double reach = 0;
    for (const Vec2& p : hull)
      reach = std::max(reach, std::abs(e.x() * (p - a).y() - e.y() * (p - a).x()));
    width = std::min(width, reach);
  }
  return hull.size() < 3 ? 0 : width;
}

// Whether the true solid is one the generator promises; `convex_faces`: every face is convex,
// so its hull's width is its width.
bool Acceptable(const TruthObject& t, bool convex_faces) {
  const geometry::Box3 b = t.polyhedron.Bounds();
  for (int axis = 0; axis < 3; ++axis) {
    const double extent = b.max()[axis] - b.min()[axis];
    if (extent < kMinSize - 1e-9 || extent > kMaxSize + 1e-9) return false;
  }
  const geometry::Polyhedron& p = t.polyhedron;
  for (const geometry::Edge& e : p.Edges()) {
    if ((p.vertices[e.vertices[0]] - p.vertices[e.vertices[1]]).norm() < kMinEdge) return false;
    if (e.planes[0] < 0 || e.planes[1] < 0) return false;
    const double angle = Degrees(std::acos(
        std::clamp(p.planes[e.planes[0]].normal().dot(p.planes[e.planes[1]].normal()), -1.0, 1.0)));
    if (angle < kMinAngleDeg || angle > 180 - kMinAngleDeg) return false;
  }
  if (convex_faces) {
    for (const geometry::PolyFace& f : p.faces) {
      std::vector<Vec3> points;
      for (int i : f.loop) points.push_back(p.vertices[i]);
      if (FaceWidth(points, p.planes[f.plane].normal()) < kMinFace) return false;
    }
  }
  return true;
}

Result<TruthObject> TruthOf(const json& shape, const ProfileKeys& keys) {
  const json scene = {
      {"format", "aex-scene/1"},
      {"name", "candidate"},
      {"workspace", {{"min", V(-1, -1, 0)}, {"max", V(1, 1, 1)}}},
      {"objects", json::array({{{"id", "x"}, {"shape", shape}, {"pose", Pose(0, 0, 0)}}})}};
  Result<Scene> s = ParseScene(scene.dump(), "candidate", keys);
  if (!s.ok()) return s.status();
  return GroundTruth(s->objects[0]);
}

// A box cut by random planes until it has the number of faces drawn (5-20), as half-spaces;
// the bottom face at z = 0 carries the centroid.
json ConvexShape(Rng& r, const ProfileKeys& keys, int* faces) {
  while (true) {
    const int want = r.Int(5, 20);
    // Many faces want room: each axis at least 15 mm and more with every face beyond six.
    const double least = std::min(0.08, kMinSize + 0.004 * std::max(0, want - 6));
    const double hx = r.Size(least, kMaxSize) / 2, hy = r.Size(least, kMaxSize) / 2,
                 h = r.Size(least, kMaxSize);
    std::vector<std::array<double, 4>> planes = {{1, 0, 0, hx},  {-1, 0, 0, hx}, {0, 1, 0, hy},
                                                 {0, -1, 0, hy}, {0, 0, 1, h},   {0, 0, -1, 0}};
    const auto shape = [&planes] {
      json p = json::array();
      for (const auto& q : planes) p.push_back(json::array({q[0], q[1], q[2], q[3]}));
      return json{{"type", "halfspaces"}, {"planes", p}};
    };
    Result<TruthObject> truth = TruthOf(shape(), keys);
    if (!truth.ok() || !Acceptable(*truth, true)) continue;
    for (int attempt = 0; attempt < 150 && truth->surfaces != want; ++attempt) {
      // Sloped tops most often, then faces near vertical and undercuts.
      const double kind = r.Uniform(0, 1);
      const double elevation = Radians(kind < 0.55   ? r.Uniform(20, 65)
                                       : kind < 0.75 ? r.Uniform(-10, 15)
                                                     : r.Uniform(-40, -12));
      const double azimuth = Radians(r.Uniform(0, 360));
      const Vec3 n(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                   std::sin(elevation));
      double lo = 1e9, hi = -1e9;
      for (const Vec3& v : truth->polyhedron.vertices) {
        lo = std::min(lo, n.dot(v));
        hi = std::max(hi, n.dot(v));
      }
      // Shallow cuts add a face; deep ones may take some away (a wedge has five).
      const double depth = want < truth->surfaces ? r.Uniform(0.3, 0.7) : r.Uniform(0.05, 0.3);
      planes.push_back({n.x(), n.y(), n.z(), hi - depth * (hi - lo)});
      Result<TruthObject> cut = TruthOf(shape(), keys);
      const bool closer =
          cut.ok() && std::abs(cut->surfaces - want) < std::abs(truth->surfaces - want);
      if (closer && Acceptable(*cut, true)) {
        truth = std::move(cut);
      } else {
        planes.pop_back();
      }
    }
    if (truth->surfaces < 5 || truth->surfaces > 20) continue;
    // It stands on its bottom face: the centroid is over it, 4 mm inside its edges or more.
    const Vec2 c(truth->centroid.x(), truth->centroid.y());
    std::vector<Vec2> bottom;
    for (const Vec3& v : truth->polyhedron.vertices) {
      if (v.z() < 1e-6) bottom.emplace_back(v.x(), v.y());
    }
    bool stands = bottom.size() >= 3;
    const std::vector<Vec2> hull = geometry::ConvexHull(bottom);
    for (size_t i = 0; stands && i < hull.size(); ++i) {
      const Vec2 a = hull[i], e = (hull[(i + 1) % hull.size()] - a).normalized();
      stands = e.x() * (c - a).y() - e.y() * (c - a).x() > 0.004;
    }
    if (!stands) continue;
    *faces = truth->surfaces;
    return shape();
  }
}

json Box(double sx, double sy, double sz, double x, double y) {
  return {{"type", "box"}, {"size", V(sx, sy, sz)}, {"pose", Pose(x, y, 0)}};
}

json Prism(std::vector<Vec2> polygon, double height) {
  Vec2 mid = Vec2::Zero();
  for (const Vec2& p : polygon) mid += p / static_cast<double>(polygon.size());
  json points = json::array();
  for (const Vec2& p : polygon) points.push_back(json::array({p.x() - mid.x(), p.y() - mid.y()}));
  return {{"type", "prism"}, {"polygon", points}, {"height", height}};
}

// A concave template with random measures; `name` says which.
json ConcaveShape(Rng& r, const ProfileKeys& keys, std::string* name) {
  const double a = kMinFace;
  while (true) {
    const int kind = r.Int(0, 5);
    json shape;
    if (kind == 0) {  // an L in plan
      const double w = r.Uniform(2 * a, kMaxSize), d = r.Uniform(2 * a, kMaxSize);
      const double arm_x = r.Uniform(a, w - a), arm_y = r.Uniform(a, d - a);
      shape = Prism({{0, 0}, {w, 0}, {w, arm_y}, {arm_x, arm_y}, {arm_x, d}, {0, d}},
                    r.Size(kMinSize, kMaxSize));
      *name = "L";
    } else if (kind == 1) {  // a T in plan
      const double w = r.Uniform(3 * a, kMaxSize), d = r.Uniform(2 * a, kMaxSize);
      const double stem = r.Uniform(a, w - 2 * a), bar = r.Uniform(a, d - a);
      const double x0 = r.Uniform(a, w - a - stem);
      shape = Prism({{x0, 0},
                     {x0 + stem, 0},
                     {x0 + stem, d - bar},
                     {w, d - bar},
                     {w, d},
                     {0, d},
                     {0, d - bar},
                     {x0, d - bar}},
                    r.Size(kMinSize, kMaxSize));
      *name = "T";
    } else if (kind == 2) {  // a U in plan
      const double w = r.Uniform(3 * a, kMaxSize), d = r.Uniform(2 * a, kMaxSize);
      const double left = r.Uniform(a, (w - a) / 2), right = r.Uniform(a, w - a - left);
      const double base = r.Uniform(a, d - a);
      shape = Prism({{0, 0},
                     {w, 0},
                     {w, d},
                     {w - right, d},
                     {w - right, base},
                     {left, base},
                     {left, d},
                     {0, d}},
                    r.Size(kMinSize, kMaxSize));
      *name = "U";
    } else if (kind == 3) {  // a step: a low block beside a high one
      const double l1 = r.Uniform(a, kMaxSize - a), l2 = r.Uniform(a, kMaxSize - l1);
      const double d = r.Size(kMinSize, kMaxSize), h1 = r.Uniform(a, kMaxSize - a),
                   h2 = r.Uniform(h1 + a, kMaxSize);
      shape = {{"type", "union"},
               {"parts", json::array({Box(l1, d, h1, -l1 / 2, 0), Box(l2, d, h2, l2 / 2, 0)})}};
      *name = "step";
    } else if (kind == 4) {  // a notch: two towers on a lower middle
      const double l1 = r.Uniform(a, 0.04), l2 = r.Uniform(a, 0.04), lm = r.Uniform(a, 0.04);
      const double d = r.Size(kMinSize, kMaxSize), h = r.Uniform(2 * a, kMaxSize),
                   hm = r.Uniform(a, h - a);
      shape = {{"type", "union"},
               {"parts", json::array({Box(l1, d, h, -lm / 2 - l1 / 2, 0), Box(lm, d, hm, 0, 0),
                                      Box(l2, d, h, lm / 2 + l2 / 2, 0)})}};
      *name = "notch";
    } else {  // a wedge on a block: its high side over the block's middle, sloping to an end
      const double w = r.Uniform(2 * a, kMaxSize), d = r.Size(kMinSize, kMaxSize);
      const double h1 = r.Uniform(a, 0.07), lw = r.Uniform(a, w - a);
      const double hw = std::min(r.Uniform(a, 0.06), kMaxSize - h1);
      const double x0 = w / 2 - lw;  // the wedge spans x0..w/2, high at x0
      const Vec3 slope = Vec3(hw, 0, lw).normalized();
      const json wedge = {
          {"type", "halfspaces"},
          {"planes",
           json::array({json::array({1, 0, 0, w / 2}), json::array({-1, 0, 0, -x0}),
                        json::array({0, 1, 0, d / 2}), json::array({0, -1, 0, d / 2}),
                        json::array({0, 0, -1, -h1 + 0.002}),
                        json::array({slope.x(), 0, slope.z(), slope.dot(Vec3(w / 2, 0, h1))})})}};
      shape = {{"type", "union"}, {"parts", json::array({Box(w, d, h1, 0, 0), wedge})}};
      *name = "wedge-on-block";
    }
    Result<TruthObject> truth = TruthOf(shape, keys);
    if (truth.ok() && Acceptable(*truth, false)) return shape;
  }
}

// The object's footprint on the table at a pose: the hull of its vertices seen from above.
std::vector<Vec2> Footprint(const TruthObject& t, double x, double y, double yaw) {
  std::vector<Vec2> points;
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (const Vec3& v : t.polyhedron.vertices)
    points.emplace_back(x + c * v.x() - s * v.y(), y + s * v.x() + c * v.y());
  return geometry::ConvexHull(points);
}

// The gap between two convex footprints; 0 when they overlap.
double Gap(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  const auto separated = [](const std::vector<Vec2>& p, const std::vector<Vec2>& q) {
    for (size_t i = 0; i < p.size(); ++i) {
      const Vec2 e = p[(i + 1) % p.size()] - p[i];
      const Vec2 n(e.y(), -e.x());  // outward for a counter-clockwise hull
      bool all_out = true;
      for (const Vec2& x : q) all_out = all_out && n.dot(x - p[i]) > 0;
      if (all_out) return true;
    }
    return false;
  };
  if (!separated(a, b) && !separated(b, a)) return 0;
  double gap = 1e9;
  for (int pass = 0; pass < 2; ++pass) {
    const std::vector<Vec2>& p = pass == 0 ? a : b;
    const std::vector<Vec2>& q = pass == 0 ? b : a;
    for (const Vec2& x : p) {
      for (size_t i = 0; i < q.size(); ++i)
        gap = std::min(gap, geometry::SegmentDistance(x, q[i], q[(i + 1) % q.size()]));
    }
  }
  return gap;
}

const char* KindName(RandomKind k) {
  return k == RandomKind::kConvex ? "convex" : k == RandomKind::kConcave ? "concave" : "mixed";
}

}  // namespace

Result<RandomKind> ParseRandomKind(const std::string& text) {
  if (text == "convex") return RandomKind::kConvex;
  if (text == "concave") return RandomKind::kConcave;
  if (text == "mixed") return RandomKind::kMixed;
  return InvalidArgument("kind '" + text + "': expected convex, concave or mixed");
}

Result<std::string> RandomSceneJson(const RandomSceneOptions& options, const ProfileKeys& keys) {
  if (options.objects < 0 || options.objects > 4) {
    return InvalidArgument("objects " + std::to_string(options.objects) +
                           ": expected 1 to 4 (or 0: as the seed says)");
  }
  Rng r(options.seed * 3 + static_cast<uint64_t>(options.kind));
  const int count = options.objects > 0 ? options.objects : r.Int(1, 4);
  // Objects are placed one after another; when one finds no place on the table, the scene
  // starts over with new shapes.
  while (true) {
    json objects = json::array();
    std::vector<std::vector<Vec2>> placed;
    for (int i = 0; i < count; ++i) {
      const bool convex = options.kind == RandomKind::kConvex ||
                          (options.kind == RandomKind::kMixed && r.Chance(0.5));
      std::string what;
      int faces = 0;
      const json shape = convex ? ConvexShape(r, keys, &faces) : ConcaveShape(r, keys, &what);
      if (convex) what = std::to_string(faces) + "-faces";
      const TruthObject truth = *TruthOf(shape, keys);
      bool found = false;
      for (int attempt = 0; attempt < 400 && !found; ++attempt) {
        const double yaw = Radians(r.Uniform(0, 360));
        double x = r.Uniform(kMargin, kTable - kMargin), y = r.Uniform(kMargin, kTable - kMargin);
        // Now and then right beside an object placed before, 10-20 mm from it.
        if (!placed.empty() && r.Chance(0.35)) {
          const std::vector<Vec2>& other =
              placed[static_cast<size_t>(r.Int(0, static_cast<int>(placed.size()) - 1))];
          Vec2 mid = Vec2::Zero();
          for (const Vec2& p : other) mid += p / static_cast<double>(other.size());
          const double heading = r.Uniform(0, 2 * M_PI), want = r.Uniform(kMinGap, 0.02);
          double lo = 0, hi = 0.3;
          for (int k = 0; k < 40; ++k) {  // the distance along the heading that leaves `want`
            const double t = (lo + hi) / 2;
            const double g = Gap(Footprint(truth, mid.x() + t * std::cos(heading),
                                           mid.y() + t * std::sin(heading), yaw),
                                 other);
            (g < want ? lo : hi) = t;
          }
          x = mid.x() + hi * std::cos(heading);
          y = mid.y() + hi * std::sin(heading);
        }
        const std::vector<Vec2> foot = Footprint(truth, x, y, yaw);
        bool fits = true;
        for (const Vec2& p : foot) {
          fits = fits && p.x() >= kMargin && p.y() >= kMargin && p.x() <= kTable - kMargin &&
                 p.y() <= kTable - kMargin;
        }
        for (const std::vector<Vec2>& other : placed) fits = fits && Gap(foot, other) >= kMinGap;
        if (!fits) continue;
        found = true;
        placed.push_back(foot);
        objects.push_back({{"id", "o" + std::to_string(i + 1) + "-" + what},
                           {"shape", shape},
                           {"pose", Pose(x, y, 0, Degrees(yaw))}});
      }
      if (!found) break;
    }
    if (static_cast<int>(objects.size()) < count) continue;
    const std::string name =
        std::string("random-") + KindName(options.kind) + "-" + std::to_string(options.seed);
    const json scene = {
        {"format", "aex-scene/1"},
        {"name", name},
        {"description", "generated by aexd sim random --seed " + std::to_string(options.seed) +
                            " --kind " + KindName(options.kind) + " --objects " +
                            std::to_string(count)},
        {"workspace", {{"min", V(0, 0, 0)}, {"max", V(kTable, kTable, 0.2)}}},
        {"seed", options.seed},
        {"objects", objects}};
    const std::string text = scene.dump(2) + "\n";
    Result<Scene> check = ParseScene(text, name, keys);
    if (!check.ok())
      return Internal("a generated scene fails the scene checks: " + check.status().message());
    return text;
  }
}

}  // namespace aex::drivers::sim
