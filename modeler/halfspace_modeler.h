// The half-space modeler (reference section 3.5): sensed planes in, a polyhedron out.
//
// Two methods build the same convex model:
//  - BuildByTripleIntersection, the reference's: a vertex for every triple of planes whose
//    3 x 3 normal matrix S is not singular (the SVD test of eqs. 3.8-3.9), kept when it lies
//    inside every other half-space and inside the bounding box; O(N^4).
//  - BuildByClipping, ours: a box clipped by each half-space in turn; O(N^2) at worst, about
//    O(N) per plane in practice, and robust to redundant and near-coincident planes.
// Both merge vertices that lie closer together than the planes' uncertainty can tell apart
// (four or more planes through one point, as at a pyramid's apex), and both report bad input
// as a status with the planes involved instead of building a wrong solid.
//
// Pure functions; thread-safe.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "geometry/box.h"
#include "modeler/polyhedron.h"

namespace aex::modeler {

// A plane as a sensor reports it: n·x = offset, n the outward unit normal, with 1-sigma
// uncertainties of the normal's direction and of the offset.
struct SensedPlane {
  Vec3 normal = Vec3::UnitZ();
  double offset = 0;
  double sigma_normal_rad = 0;
  double sigma_offset_m = 0;
};

enum class ModelStatus {
  kOk,
  kInsufficient,  // fewer than four planes (none inside a bounding box): no solid can be bounded
  kInvalid,       // a plane is not finite or its normal is not unit
  kUnbounded,     // the half-spaces leave a direction open
  kEmpty,         // the half-spaces have no common interior
};
const char* Name(ModelStatus status);

struct ModelOptions {
  // The object's bounding box from sensing. Vertices must lie inside it (with the margin);
  // when some direction is left open by the planes, the box closes it and the model is
  // marked incomplete (its box faces listed in Model::box_faces).
  std::optional<geometry::Box3> bounds;
  double bounds_margin_m = 1e-3;
  // Two vertices closer than this many standard deviations of their difference (from the
  // planes' uncertainty, along the line joining them) merge into one.
  double merge_sigmas = 3.0;
  // Vertices closer than this always merge (exact planes).
  double min_merge_m = 1e-7;
};

struct Model {
  ModelStatus status = ModelStatus::kOk;
  std::string message;                // for a status other than kOk: what is wrong, naming planes
  std::vector<int> planes;            // the planes a message names
  Polyhedron polyhedron;              // its planes are the inputs, in order
  std::vector<int> redundant_planes;  // inputs that bound no face
  // Sides of the bounding box that close the model where no sensed plane does (-1..-6 for
  // -x, +x, -y, +y, -z, +z); empty for a model bounded by its planes alone.
  std::vector<int> box_faces;
  double merge_distance_m = 0;  // the largest distance at which vertices were merged

  bool ok() const { return status == ModelStatus::kOk; }
};

Model BuildByClipping(std::span<const SensedPlane> planes, const ModelOptions& options = {});

// A concave object as a union of convex cells (the reference's Wedge ∪ Block), each given by
// its planes: the cells are built by clipping, then their union's boundary is taken (coplanar
// faces merged, faces where cells meet removed). The result's planes are the distinct planes
// of the boundary, not the inputs. Errors name the cell.
Model BuildUnion(std::span<const std::vector<SensedPlane>> cells, const ModelOptions& options = {});
Model BuildByTripleIntersection(std::span<const SensedPlane> planes,
                                const ModelOptions& options = {});

// Convenience: exact planes with no uncertainty.
std::vector<SensedPlane> ExactPlanes(std::span<const geometry::Plane> planes);

}  // namespace aex::modeler
