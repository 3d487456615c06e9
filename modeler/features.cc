#include "modeler/features.h"

#include <algorithm>
#include <cmath>

namespace aex::modeler {

namespace {
constexpr double kDeg = 180.0 / M_PI;

bool Parallel(const Vec3& a, const Vec3& b, double tolerance_deg) {
  return std::abs(a.dot(b)) >= std::cos(tolerance_deg / kDeg);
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
