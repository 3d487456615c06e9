// The pictures of docs/experiments.md, made from what an exploration kept on its blackboard:
// the camera's image and its thresholded image, the laser's coarse scans, the models after each
// step, the composite imprints; and a sheet of solids beside each other (generated shapes and
// their models). Plots are drawn by gnuplot (Debian's gnuplot-nox), pictures of solids by the
// modeler's renderer.
//
// Not thread-safe (gnuplot runs as a child process).
#pragma once

#include <string>
#include <vector>

#include "base/status.h"
#include "blackboard/state.h"
#include "blackboard/store.h"
#include "geometry/box.h"
#include "geometry/polyhedron.h"

namespace aex::evidence {

// The first observation of `kind` (an "image" or a "thresholded_image", PGM) as a PNG file.
// Errors: no such observation, one that is not an image, a file that cannot be written.
Status WriteObservationImage(const blackboard::State& s, const blackboard::Store& store,
                             const std::string& kind, const std::string& path);

// The coarse scans (range.surface_count's "range_scans") of the first object scanned, one panel
// per direction: height over the scan position, a curve per scan line. Errors: no scans, gnuplot
// missing or failing.
Status WriteScansPlot(const blackboard::State& s, const blackboard::Store& store,
                      const std::string& path);

// The solids of the cell after each step that changed an object's box or model: each object's
// model where it has one, else its box (a flat 2-D box from the camera shown 1 mm high), framed on
// what was found (the workspace when nothing was); tiles of up to 16 steps in rows of four, each
// captioned. Returns the captions, in order. Errors: a file that cannot be written.
Result<std::vector<std::string>> WriteStepsPicture(const blackboard::State& s,
                                                   const geometry::Box3& workspace,
                                                   const std::string& path);

// A PNG file of the report's imprint (image_png_base64). Errors: none there, a bad encoding.
Status WriteImprint(const std::string& png_base64, const std::string& path);

// A sheet of pairs of solids (each pair side by side, three pairs a row), each pair captioned.
struct Pair {
  geometry::Polyhedron left, right;  // right may be empty (no model)
  std::string caption;
};
Status WriteSheet(const std::vector<Pair>& pairs, const std::string& path);

// Runs gnuplot on `script` (which sets its own output). Errors: gnuplot not installed (run
// scripts/setup.sh), or its exit status.
Status Gnuplot(const std::string& script);

}  // namespace aex::evidence
