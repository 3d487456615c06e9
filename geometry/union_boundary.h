// The boundary of a union of convex cells (the reference's "Wedge ∪ Block"): a Polyhedron in
// which coplanar faces of different cells are merged, faces where cells touch or overlap are
// removed, and every face is a loop (counter-clockwise seen from outside; holes clockwise)
// on one of the distinct planes. Edges meet properly: a vertex of one face that lies on an
// edge of another is in both loops.
//
// Each plane of the result is worked out in its own 2-D frame: the faces on it (from either
// side) and the cells' cross-sections through it are convex polygons; their edges are split
// where they cross, each piece is kept when the region on one side of it is boundary and on
// the other is not, and the pieces are chained into loops. O(E^2) per plane for E polygon
// edges on it: meant for objects of tens of faces.
//
// Pure function; thread-safe.
#pragma once

#include <span>

#include "base/status.h"
#include "geometry/polyhedron.h"
#include "geometry/polytope.h"

namespace aex::geometry {

// `tolerance` (metres) decides when planes are the same and when points coincide.
// Errors: no cell, an empty cell.
Result<Polyhedron> UnionBoundary(std::span<const ConvexPolytope> cells, double tolerance = 1e-7);

}  // namespace aex::geometry
