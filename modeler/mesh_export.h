// Writing a model out: OBJ and PLY (one polygon per face loop, holes triangulated), ASCII STL
// (triangles), and the triangulation they share. Units are metres, as everywhere in aex.
//
// Pure functions; thread-safe.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "geometry/polygon.h"
#include "modeler/polyhedron.h"

namespace aex::modeler {

struct Triangle {
  std::array<int, 3> vertices;  // counter-clockwise seen from outside
  int plane = -1;
};

// Every face as triangles (ear clipping; a hole is first bridged to its outer loop).
std::vector<Triangle> Triangulate(const Polyhedron& p);

std::string ToObj(const Polyhedron& p, const std::string& name);
std::string ToPly(const Polyhedron& p);
std::string ToStl(const Polyhedron& p, const std::string& name);

}  // namespace aex::modeler
