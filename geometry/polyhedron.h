// Polyhedron: a solid's boundary (a B-rep) as the modeler and the simulator build it — vertices,
// and faces that are loops of vertex indices, counter-clockwise seen from outside, each on one of
// the input planes. A concave object's plane may carry several loops (list each), and a face with a
// hole has the hole as a loop of its own that runs clockwise seen from outside (is_hole).
//
// Also the derived structure a caller asks of a model: edges with the faces on each side, the
// surface adjacency graph (Figure 3.4 of the reference), the completeness check of section 3.5
// and Euler's formula. A value type; thread-compatible.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "geometry/box.h"
#include "geometry/plane.h"

namespace aex::geometry {

// Six times the signed volume of the cone from the origin over one face loop: summed over
// a closed, outward-oriented boundary it is six times the enclosed volume.
double SixfoldConeVolume(const std::vector<Vec3>& vertices, const std::vector<int>& loop);

// The area of a planar polygon in space, its corners in order (half the length of the sum of
// its edges' cross products).
double PolygonArea(const std::vector<Vec3>& corners);

struct PolyFace {
  int plane = -1;         // index of the input plane the face lies on
  std::vector<int> loop;  // vertex indices
  bool is_hole = false;
};

struct Edge {
  std::array<int, 2> vertices{};      // a < b
  std::array<int, 2> planes{-1, -1};  // the planes of the faces on either side
};

struct Polyhedron {
  std::vector<Vec3> vertices;
  std::vector<Plane> planes;  // the input planes, by index
  std::vector<PolyFace> faces;

  // Distinct planes that carry a face: the model's surfaces.
  std::vector<int> SurfacePlanes() const;
  // Each undirected edge once, with the planes on both sides.
  std::vector<Edge> Edges() const;
  // For each plane index, the planes it shares an edge with (sorted); empty for a plane that
  // bounds nothing.
  std::vector<std::vector<int>> Adjacency() const;
  // The reference's check before a model is declared complete: every surface has at least
  // two adjacent surfaces. Returns the planes that fail it.
  std::vector<int> SurfacesWithFewerThanTwoNeighbours() const;
  // Every edge has exactly two faces, one on each side (a closed, consistently oriented
  // boundary).
  bool IsClosed() const;
  // V - E + F, counting face loops that are not holes as faces, and the Euler-Poincare
  // characteristic V - E + F - H (H holes), which is 2 for a solid without through-holes.
  int EulerCharacteristic() const;
  int EulerPoincare() const;

  // Unordered pairs of surface planes whose normals are parallel or opposite within
  // `tolerance_deg` (the report's parallel_pairs).
  int ParallelPairs(double tolerance_deg = 2.0) const;
  // Vertices used by some face.
  int UsedVertexCount() const;

  double Volume() const;
  Box3 Bounds() const;
};

}  // namespace aex::geometry
