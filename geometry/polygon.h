// Polygon2: a closed polygon in a plane (the table plane, a face's own frame), its vertices in
// order without repeating the first. Value type; thread-compatible.
#pragma once

#include <array>
#include <vector>

#include "geometry/box.h"
#include "geometry/pose.h"

namespace aex::geometry {

class Polygon2 {
 public:
  Polygon2() = default;
  explicit Polygon2(std::vector<Vec2> vertices) : vertices_(std::move(vertices)) {}

  const std::vector<Vec2>& vertices() const { return vertices_; }
  size_t size() const { return vertices_.size(); }

  // Shoelace area: positive when the vertices run counter-clockwise.
  double SignedArea() const;
  double Area() const;
  bool IsCounterClockwise() const { return SignedArea() > 0.0; }
  // Area centroid; the vertex mean for a degenerate (zero-area) polygon.
  Vec2 Centroid() const;
  double Perimeter() const;
  Box2 Bounds() const;

  // True when no two non-adjacent edges touch and no adjacent edges fold back: a simple
  // polygon with three or more vertices and non-zero area. O(n^2), fine for the few dozen
  // vertices of an object outline.
  bool IsSimple() const;
  // Even-odd rule; a point on the boundary may go either way.
  bool Contains(const Vec2& p) const;
  // True when every turn has the same sign (collinear vertices allowed).
  bool IsConvex() const;

  // Triangles (vertex indices, counter-clockwise) covering a simple counter-clockwise
  // polygon, by ear clipping; empty for a polygon that is not simple.
  std::vector<std::array<int, 3>> Triangulate() const;

  // The same polygon with its order reversed.
  Polygon2 Reversed() const;

 private:
  std::vector<Vec2> vertices_;
};

// The distance from `p` to the segment from `a` to `b`.
double SegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b);

// The convex hull of the points, counter-clockwise, without collinear points (Andrew's
// monotone chain); fewer than three distinct points give what there is.
std::vector<Vec2> ConvexHull(std::vector<Vec2> points);

// Whether `p` lies inside the convex hull `hull` (as ConvexHull gives it: one or two points
// allowed) or within `margin` of it.
bool NearConvexHull(const std::vector<Vec2>& hull, const Vec2& p, double margin);

// The least-squares line through `points` (two or more): their mean and their principal axis
// (unit; which way it points is the eigen-solver's choice: callers orient it).
struct FittedLine {
  Vec2 point = Vec2::Zero(), direction = Vec2::UnitX();
};
FittedLine FitLine(const std::vector<Vec2>& points);

// The length and width of a shape: the sides of the smallest-area rectangle around the points
// (one side on an edge of their hull: rotating calipers), longer first.
struct Extent {
  double length = 0, width = 0;
};
Extent MinAreaExtent(const std::vector<Vec2>& points);

}  // namespace aex::geometry
