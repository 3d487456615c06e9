// A picture of a model: flat-shaded faces and dark edges, seen from a chosen direction with an
// orthographic camera, as 8-bit grey levels (knowledge_sources/common/png.h encodes them as a
// PNG for reports and clients).
//
// Pure functions; thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "geometry/box.h"
#include "modeler/polyhedron.h"

namespace aex::modeler {

struct View {
  int width = 480;
  int height = 360;
  double azimuth_deg = 35;    // about +z, from +x toward +y
  double elevation_deg = 30;  // above the table plane
};

// Grey levels, row by row from the top: background 255, faces 60-230 by how squarely they
// face the light, edges 20.
std::vector<uint8_t> RenderGrey(const Polyhedron& p, const View& view);

// Several solids in one picture, framed on `frame` rather than on themselves, so that pictures
// of successive steps of an exploration (framed on the workspace) line up.
std::vector<uint8_t> RenderGrey(const std::vector<Polyhedron>& solids, const geometry::Box3& frame,
                                const View& view);

}  // namespace aex::modeler
