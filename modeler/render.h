// A picture of a model: flat-shaded faces and dark edges, seen from a chosen direction with an
// orthographic camera, encoded as an 8-bit grey PNG so that reports and clients can show it.
//
// Pure functions; thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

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

// A PNG file's bytes for a grey image (stored, uncompressed deflate blocks: no zlib needed).
std::vector<uint8_t> EncodePngGrey(const std::vector<uint8_t>& pixels, int width, int height);

std::vector<uint8_t> RenderPng(const Polyhedron& p, const View& view = {});

}  // namespace aex::modeler
