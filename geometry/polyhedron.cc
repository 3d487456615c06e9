#include "geometry/polyhedron.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "geometry/angles.h"

namespace aex::geometry {

std::vector<int> Polyhedron::SurfacePlanes() const {
  std::set<int> s;
  for (const PolyFace& f : faces) s.insert(f.plane);
  return {s.begin(), s.end()};
}

std::vector<Edge> Polyhedron::Edges() const {
  std::map<std::pair<int, int>, Edge> edges;
  for (const PolyFace& f : faces) {
    const size_t n = f.loop.size();
    for (size_t i = 0; i < n; ++i) {
      const int a = f.loop[i], b = f.loop[(i + 1) % n];
      const auto key = std::minmax(a, b);
      Edge& e = edges[key];
      e.vertices = {key.first, key.second};
      // The face that runs a -> b with a < b is the first side.
      e.planes[a < b ? 0 : 1] = f.plane;
    }
  }
  std::vector<Edge> out;
  out.reserve(edges.size());
  for (auto& [key, e] : edges) out.push_back(e);
  return out;
}

std::vector<std::vector<int>> Polyhedron::Adjacency() const {
  std::vector<std::set<int>> sets(planes.size());
  for (const Edge& e : Edges()) {
    const int p = e.planes[0], q = e.planes[1];
    if (p >= 0 && q >= 0 && p != q) {
      sets[p].insert(q);
      sets[q].insert(p);
    }
  }
  std::vector<std::vector<int>> out;
  for (const auto& s : sets) out.emplace_back(s.begin(), s.end());
  return out;
}

std::vector<int> Polyhedron::SurfacesWithFewerThanTwoNeighbours() const {
  const auto adjacency = Adjacency();
  std::vector<int> out;
  for (int p : SurfacePlanes()) {
    if (adjacency[p].size() < 2) out.push_back(p);
  }
  return out;
}

bool Polyhedron::IsClosed() const {
  std::map<std::pair<int, int>, int> directed;
  for (const PolyFace& f : faces) {
    const size_t n = f.loop.size();
    for (size_t i = 0; i < n; ++i) ++directed[{f.loop[i], f.loop[(i + 1) % n]}];
  }
  for (const auto& [edge, count] : directed) {
    if (count != 1) return false;
    auto back = directed.find({edge.second, edge.first});
    if (back == directed.end() || back->second != 1) return false;
  }
  return !faces.empty();
}

int Polyhedron::EulerCharacteristic() const {
  std::set<int> used;
  int face_count = 0;
  for (const PolyFace& f : faces) {
    used.insert(f.loop.begin(), f.loop.end());
    face_count += f.is_hole ? 0 : 1;
  }
  return static_cast<int>(used.size()) - static_cast<int>(Edges().size()) + face_count;
}

int Polyhedron::EulerPoincare() const {
  int holes = 0;
  for (const PolyFace& f : faces) holes += f.is_hole ? 1 : 0;
  return EulerCharacteristic() - holes;
}

int Polyhedron::ParallelPairs(double tolerance_deg) const {
  const std::vector<int> surfaces = SurfacePlanes();
  const double limit = std::cos(Radians(tolerance_deg));
  int pairs = 0;
  for (size_t i = 0; i < surfaces.size(); ++i) {
    for (size_t j = i + 1; j < surfaces.size(); ++j) {
      pairs += std::abs(planes[surfaces[i]].normal().dot(planes[surfaces[j]].normal())) >= limit;
    }
  }
  return pairs;
}

int Polyhedron::UsedVertexCount() const {
  std::set<int> used;
  for (const PolyFace& f : faces) used.insert(f.loop.begin(), f.loop.end());
  return static_cast<int>(used.size());
}

double PolygonArea(const std::vector<Vec3>& corners) {
  Vec3 twice = Vec3::Zero();
  for (size_t i = 0; i < corners.size(); ++i)
    twice += corners[i].cross(corners[(i + 1) % corners.size()]);
  return 0.5 * twice.norm();
}

double SixfoldConeVolume(const std::vector<Vec3>& vertices, const std::vector<int>& loop) {
  double six_v = 0.0;
  if (loop.empty()) return six_v;
  const Vec3& a = vertices[loop[0]];
  for (size_t i = 1; i + 1 < loop.size(); ++i) {
    six_v += a.dot(vertices[loop[i]].cross(vertices[loop[i + 1]]));
  }
  return six_v;
}

double Polyhedron::Volume() const {
  double six_v = 0.0;
  for (const PolyFace& f : faces) six_v += SixfoldConeVolume(vertices, f.loop);
  return six_v / 6.0;
}

Box3 Polyhedron::Bounds() const {
  Box3 b;
  for (const PolyFace& f : faces) {
    for (int v : f.loop) b.Extend(vertices[v]);
  }
  return b;
}

}  // namespace aex::geometry
