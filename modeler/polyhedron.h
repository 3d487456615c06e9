// The modeler's output type is the geometry library's Polyhedron: see geometry/polyhedron.h.
#pragma once

#include "geometry/polyhedron.h"

namespace aex::modeler {

using geometry::Edge;
using geometry::PolyFace;
using geometry::Polyhedron;
using geometry::Vec3;

}  // namespace aex::modeler
