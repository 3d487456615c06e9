#include "modeler/features.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace aex::modeler {

namespace {
constexpr double kDeg = 180.0 / M_PI;

bool Parallel(const Vec3& a, const Vec3& b, double tolerance_deg) {
  return std::abs(a.dot(b)) >= std::cos(tolerance_deg / kDeg);
}
}  // namespace

Features ComputeFeatures(const Polyhedron& p, double parallel_tolerance_deg) {
  Features f;
  const std::vector<int> surfaces = p.SurfacePlanes();
  f.surfaces = static_cast<int>(surfaces.size());
  std::set<int> used;
  for (const PolyFace& face : p.faces) used.insert(face.loop.begin(), face.loop.end());
  f.vertices = static_cast<int>(used.size());
  f.edges = static_cast<int>(p.Edges().size());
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
  return p.planes[a].AngleTo(p.planes[b]) * kDeg;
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
  return std::acos(std::clamp(std::abs(da.dot(db)), 0.0, 1.0)) * kDeg;
}

}  // namespace aex::modeler
