// Features of a model (Table 3.6 of the reference, and the columns of Tables 5.1-5.5 as
// docs/report-format.md defines them): counts of surfaces, vertices, edges and parallel pairs, the
// volume, and distance and angle queries between surfaces, vertices and edges.
//
// Pure functions; thread-safe.
#pragma once

#include "modeler/polyhedron.h"

namespace aex::modeler {

struct Features {
  int surfaces = 0;  // planes that bound the model
  int vertices = 0;  // of its boundary
  int edges = 0;
  int parallel_pairs = 0;  // unordered pairs of surfaces parallel or opposite within 2 deg
  double volume_m3 = 0;
};

Features ComputeFeatures(const Polyhedron& p, double parallel_tolerance_deg = 2.0);

// The features of what was sensed, for a model closed by its bounding box: only the planes
// marked in `sensed` (by plane index) count as surfaces; a vertex counts when every face
// through it is a sensed one, an edge when both of its faces are. The volume is the whole
// model's.
Features SensedFeatures(const Polyhedron& p, const std::vector<bool>& sensed,
                        double parallel_tolerance_deg = 2.0);

// Angle between the outward normals of two planes, degrees in [0, 180].
double AngleBetweenSurfacesDeg(const Polyhedron& p, int plane_a, int plane_b);
// The distance between two parallel (or opposite) planes; 0 for planes that meet.
double DistanceBetweenSurfaces(const Polyhedron& p, int plane_a, int plane_b,
                               double parallel_tolerance_deg = 2.0);
double DistanceBetweenVertices(const Polyhedron& p, int a, int b);
// Angle between the directions of two edges (vertex pairs), degrees in [0, 90].
double AngleBetweenEdgesDeg(const Polyhedron& p, const Edge& a, const Edge& b);

}  // namespace aex::modeler
