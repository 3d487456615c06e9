// ConvexPolytope: a bounded convex polyhedron as vertices and faces, built by clipping a box
// by half-spaces n·x <= d one after another. Each face remembers which input plane made it
// (or which side of the starting box it is), and lists its vertices counter-clockwise seen
// from outside.
//
// Clipping costs O(V) per plane: the vertices are scanned once, and only the faces that have a
// vertex outside the new half-space are rebuilt. A plane that cuts nothing leaves the polytope
// as it was (it is redundant). A value type; thread-compatible.
#pragma once

#include <functional>
#include <vector>

#include "geometry/box.h"
#include "geometry/plane.h"

namespace aex::geometry {

class ConvexPolytope {
 public:
  // Face ids of the starting box: -1 .. -6 for -x, +x, -y, +y, -z, +z.
  static constexpr int kBoxFaceBase = -1;

  struct Face {
    int id = 0;              // the plane id given to Clip, or a box face (negative)
    Plane plane;             // outward
    std::vector<int> loop;   // vertex indices, counter-clockwise seen from outside
  };

  // The empty polytope.
  ConvexPolytope() = default;
  // The box itself; an empty box gives the empty polytope.
  static ConvexPolytope FromBox(const Box3& box);

  // Keeps the part with n·x <= d + eps; `id` (>= 0) labels the face the plane makes. Points
  // within eps of the plane count as on it. A side of the starting box that the plane lies on
  // becomes the plane's face. Returns true when the polytope changed.
  bool Clip(const Plane& plane, int id, double eps);

  bool empty() const { return faces_.empty(); }
  // Vertex positions; some may be unused after clipping until Compact().
  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<Face>& faces() const { return faces_; }

  // Drops unused vertices and renumbers the loops.
  void Compact();
  // Collapses every edge (a, b) for which collapse(a, b) is true into one vertex at the mean
  // of the vertices merged, drops faces left with fewer than three distinct vertices, and
  // compacts. Vertex indices passed to `collapse` are those of vertices() after Compact().
  void CollapseEdges(const std::function<bool(int, int)>& collapse);
  // CollapseEdges for edges shorter than `tolerance`.
  void MergeCloseVertices(double tolerance);

  // By the divergence theorem over the faces.
  double Volume() const;
  Box3 Bounds() const;
  // True when a box face (negative id) is still part of the boundary.
  bool TouchesBox() const;

 private:
  std::vector<Vec3> vertices_;
  std::vector<Face> faces_;
  std::vector<char> alive_;  // per vertex: used by a face
  size_t unused_ = 0;  // vertices dropped since the last Compact()
};

}  // namespace aex::geometry
