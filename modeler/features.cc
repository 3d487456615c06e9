#include "modeler/features.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "geometry/angles.h"

namespace aex::modeler {

namespace {

bool Parallel(const Vec3& a, const Vec3& b, double tolerance_deg) {
  return std::abs(a.dot(b)) >= std::cos(geometry::Radians(tolerance_deg));
}
}  // namespace

Features ComputeFeatures(const Polyhedron& p, double parallel_tolerance_deg) {
  Features f;
  f.surfaces = static_cast<int>(p.SurfacePlanes().size());
  f.vertices = p.UsedVertexCount();
  f.edges = static_cast<int>(p.Edges().size());
  f.parallel_pairs = p.ParallelPairs(parallel_tolerance_deg);
  f.volume_m3 = p.Volume();
  return f;
}

Features SensedFeatures(const Polyhedron& p, const std::vector<bool>& sensed_planes,
                        double parallel_tolerance_deg) {
  const auto sensed = [&](int plane) {
    return plane >= 0 && static_cast<size_t>(plane) < sensed_planes.size() && sensed_planes[plane];
  };
  Features f;
  std::vector<int> surfaces;
  for (int q : p.SurfacePlanes()) {
    if (sensed(q)) surfaces.push_back(q);
  }
  f.surfaces = static_cast<int>(surfaces.size());
  std::map<int, bool> vertex_sensed;  // every face through it is sensed
  for (const PolyFace& face : p.faces) {
    for (int v : face.loop) {
      auto [it, fresh] = vertex_sensed.emplace(v, true);
      it->second = it->second && sensed(face.plane);
    }
  }
  for (const auto& [v, all] : vertex_sensed) f.vertices += all ? 1 : 0;
  for (const Edge& e : p.Edges()) f.edges += sensed(e.planes[0]) && sensed(e.planes[1]) ? 1 : 0;
  for (size_t i = 0; i < surfaces.size(); ++i) {
    for (size_t j = i + 1; j < surfaces.size(); ++j) {
      f.parallel_pairs += Parallel(p.planes[surfaces[i]].normal(), p.planes[surfaces[j]].normal(),
                                   parallel_tolerance_deg);
    }
  }
  f.volume_m3 = p.Volume();
  return f;
}

double AngleBetweenSurfacesDeg(const Polyhedron& p, int a, int b) {
  return geometry::Degrees(p.planes[a].AngleTo(p.planes[b]));
}

double DistanceBetweenSurfaces(const Polyhedron& p, int a, int b, double tolerance_deg) {
  const auto& pa = p.planes[a];
  const auto& pb = p.planes[b];
  if (!Parallel(pa.normal(), pb.normal(), tolerance_deg)) return 0.0;
  // A point of plane a, measured against plane b.
  return std::abs(pb.SignedDistance(pa.offset() * pa.normal()));
}

double DistanceBetweenVertices(const Polyhedron& p, int a, int b) {
  return (p.vertices[a] - p.vertices[b]).norm();
}

double AngleBetweenEdgesDeg(const Polyhedron& p, const Edge& a, const Edge& b) {
  const Vec3 da = (p.vertices[a.vertices[1]] - p.vertices[a.vertices[0]]).normalized();
  const Vec3 db = (p.vertices[b.vertices[1]] - p.vertices[b.vertices[0]]).normalized();
  return geometry::Degrees(std::acos(std::clamp(std::abs(da.dot(db)), 0.0, 1.0)));
}

}  // namespace aex::modeler
