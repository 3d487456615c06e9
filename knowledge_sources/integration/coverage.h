// What the measurements on a surface left unseen of its face in the model. The model closes an
// object with the planes that were measured, but a plane need not have been measured all over
// its face: a side measured half-way up, which the model carries down to the table, can hide an
// undercut beneath it that no sensor has looked at. The part of a face that no measurement came
// near is, like a face of the bounding box, a place to verify (reference section 5.3's
// hypothesise-and-verify, asked of every part of the model).
//
// Pure functions; thread-safe.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "geometry/polyhedron.h"

namespace aex::knowledge_sources::integration {

struct CoverageOptions {
  double step_m = 0.002;    // the face is sampled on a grid this fine
  double margin_m = 0.003;  // a sample this near a measurement's hull was seen
  // A part smaller than this, or narrower (twice the largest distance from a point of it to
  // its edge), is what lies between measurements and along a face's edges, where no reading
  // lands.
  double least_area_m2 = 100e-6;
  double least_width_m = 0.005;
};

struct UnseenPart {
  std::vector<geometry::Vec3> corners;  // the convex hull of the part, on the face's plane
  geometry::Vec3 centre = geometry::Vec3::Zero();
  double area_m2 = 0;  // of the part
  double face_m2 = 0;  // of the faces on the plane
};

// The largest connected part of the faces of `poly` on plane `plane` (holes left out) that lies
// farther than the margin from the convex hull of every measurement's points (each measurement
// the points one estimate of the surface holds, taken onto the plane); nothing when that part
// is smaller or narrower than the options allow.
std::optional<UnseenPart> LargestUnseenPart(
    const geometry::Polyhedron& poly, int plane,
    std::span<const std::vector<geometry::Vec3>> measurements, const CoverageOptions& options = {});

}  // namespace aex::knowledge_sources::integration
