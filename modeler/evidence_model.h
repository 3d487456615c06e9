// A model that may be concave, from the planes plus what sensing found (reference section
// 3.5: "for concave objects ... it is necessary to rely on sensed information to verify the
// existence of each of the computed vertices").
//
// The planes cut the bounding box into the cells of their arrangement. A cell is material when
// it lies inside every half-space (the convex model), or when sensing touched material in it:
// points measured on a face, taken a little inside that face, lie in a material cell (two or
// more, clear of the cell's other faces by their planes' uncertainty). A cell
// around a vertex that sensing looked for and found absent is empty, whatever else holds. The
// model is the boundary of the material cells, with the vertices that no sensing has
// confirmed listed for verification. For a convex object this is the convex model; for a
// concave one, the faces' measured points bring back the parts that the inner faces' planes
// cut away.
//
// Pure function; thread-safe.
#pragma once

#include <span>
#include <vector>

#include "modeler/halfspace_modeler.h"

namespace aex::modeler {

struct Evidence {
  // For each plane (same index as the planes), the points sensing measured on it.
  std::vector<std::vector<Vec3>> patches;
  std::vector<Vec3> confirmed_vertices;  // located by touch
  std::vector<Vec3> rejected_vertices;   // looked for and found absent
};

struct EvidenceOptions {
  ModelOptions model;               // `bounds` is required
  double patch_depth_m = 0.001;     // how far inside its face a measured point is material
  double seed_margin_sigmas = 2.0;  // how far inside a cell's other faces a point must lie,
  double seed_margin_m = 0.001;     // and at least this (a laser's spot half over an edge)
  int least_seeds = 2;              // measured points that make a cell material
  double vertex_match_m = 0.004;    // a sensed vertex this close to a model vertex is that vertex
  double free_side_m = 0.002;       // how far outside its face a reading's beam came through
  double buried_step_m = 0.001;     // the step along a face's normal through what fronts it
};

// A face with material in front of its measured points (where the beam came through).
struct BuriedFace {
  int plane = 0;
  int points = 0;         // its measured points
  int buried = 0;         // of them, those with material in front
  double depth_m = 0;     // how far the material in front reaches along the normal, on average
  double lowest_z_m = 0;  // the lowest of the readings with material in front, on the plane
};

struct EvidenceModel {
  Model model;    // planes of the boundary, as BuildUnion returns them
  int cells = 0;  // arrangement cells inside the bounds
  int material_cells = 0;
  std::vector<int> unconfirmed;  // model vertices no sensing has confirmed
  std::vector<BuriedFace> buried;
};

EvidenceModel BuildFromEvidence(std::span<const SensedPlane> planes, const Evidence& evidence,
                                const EvidenceOptions& options);

}  // namespace aex::modeler
