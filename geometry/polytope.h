// ConvexPolytope: a bounded convex polyhedron as vertices and faces, built by clipping a box
// by half-spaces n·x <= d one after another. Each face remembers which input plane made it
// (or which side of the starting box it is), and lists its vertices counter-clockwise seen
// from outside.
//
// Clipping a plane costs about the size of the part it cuts off: a greedy walk along edges
// finds the vertex farthest beyond the plane (on a convex polytope the first local maximum of
// a linear function is the global one), a search from it finds every vertex beyond, and only
// the faces around those are rebuilt. A plane that cuts nothing leaves the polytope as it was
// (it is redundant). A value type; thread-compatible.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "geometry/box.h"
#include "geometry/plane.h"

namespace aex::geometry {

// A short list of ints kept inline (a vertex of a polytope is on three or four faces, rarely
// more), spilling to the heap only when it grows past the inline space.
class SmallIntList {
 public:
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const int* begin() const { return size_ <= kInline ? inline_ : heap_.data(); }
  const int* end() const { return begin() + size_; }
  void clear() {
    size_ = 0;
    heap_.clear();
  }
  void push_back(int x) {
    if (size_ < kInline) {
      inline_[size_++] = x;
      return;
    }
    if (size_ == kInline) heap_.assign(inline_, inline_ + kInline);
    heap_.push_back(x);
    ++size_;
  }
  void erase(int x) {
    int* data = size_ <= kInline ? inline_ : heap_.data();
    size_t kept = 0;
    for (size_t i = 0; i < size_; ++i) {
      if (data[i] != x) data[kept++] = data[i];
    }
    if (size_ > kInline && kept <= kInline) std::copy(heap_.begin(), heap_.begin() + kept, inline_);
    if (kept > kInline)
      heap_.resize(kept);
    else
      heap_.clear();
    size_ = kept;
  }

 private:
  static constexpr size_t kInline = 6;
  int inline_[kInline] = {};
  std::vector<int> heap_;
  size_t size_ = 0;
};

class ConvexPolytope {
 public:
  // Face ids of the starting box: -1 .. -6 for -x, +x, -y, +y, -z, +z.
  static constexpr int kBoxFaceBase = -1;

  struct Face {
    int id = 0;             // the plane id given to Clip, or a box face (negative)
    Plane plane;            // outward
    std::vector<int> loop;  // vertex indices, counter-clockwise seen from outside
  };

  // The empty polytope.
  ConvexPolytope() = default;
  // The box itself; an empty box gives the empty polytope.
  static ConvexPolytope FromBox(const Box3& box);

  // Keeps the part with n·x <= d + eps; `id` (>= 0) labels the face the plane makes. Points
  // within eps of the plane count as on it. A side of the starting box that the plane lies on
  // becomes the plane's face. Returns true when the polytope changed.
  bool Clip(const Plane& plane, int id, double eps);

  bool empty() const { return live_faces_ == 0; }
  // Vertex positions and faces. After clipping, some vertices may be unused and some faces
  // dead (an empty loop) until Compact(); the methods below skip them.
  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<Face>& faces() const { return faces_; }

  // Drops unused vertices and dead faces and renumbers the loops.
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
  void RebuildIncidence();
  double Distance(const Plane& plane, int v);
  // The live vertex with the largest signed distance, found by walking uphill from `start`.
  int Farthest(const Plane& plane, int start);
  void Neighbours(int v, std::vector<int>* out) const;
  void Clear();

  std::vector<Vec3> vertices_;
  std::vector<Face> faces_;
  std::vector<char> alive_;             // per vertex: used by a face
  std::vector<SmallIntList> incident_;  // per vertex: the faces that use it
  size_t live_faces_ = 0;
  size_t unused_ = 0;      // vertices dropped since the last Compact()
  size_t dead_faces_ = 0;  // faces dropped since the last Compact()
  int hint_ = 0;           // where the next walk starts
  // Signed distances to the plane being clipped, valid where stamp_ == clip_.
  std::vector<double> dist_;
  std::vector<uint32_t> stamp_;
  std::vector<uint32_t> queued_;     // per vertex: found beyond the plane in clip queued_[v]
  std::vector<uint32_t> face_mark_;  // per face: to rebuild in clip face_mark_[f]
  uint32_t clip_ = 0;
  // Reused between clips, to spare allocations.
  std::vector<int> scratch_out_, scratch_around_, scratch_affected_, scratch_cap_, scratch_loop_;
  std::vector<std::pair<uint64_t, int>> scratch_cut_;
  std::vector<std::pair<double, int>> scratch_angle_;
};

}  // namespace aex::geometry
