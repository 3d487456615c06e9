// Edges and vertices of a flat face from tactile imprints (reference section 4.3.3): the pad,
// pressed flat on the face, shows an edge where the contact stops inside the pad; the points
// between the last taxels in contact and the first ones not give a coarse line by the Hough
// transform (a corner under the pad: its longer edge), refined by minimum squared error over
// the points near it.
// The lines found around the face, merged and taken in order, bound it: consecutive ones meet
// at its vertices.
//
// Pure functions; thread-safe.
#pragma once

#include <optional>
#include <vector>

#include "drivers/devices.h"
#include "geometry/plane.h"
#include "geometry/pose.h"

namespace aex::knowledge_sources::tactile {

// A face's own 2-D frame: its plane, an origin on it, and two in-plane axes.
struct FaceFrame {
  geometry::Vec3 origin, u, v, n;
  static FaceFrame Of(const geometry::Plane& plane, const geometry::Vec3& near);
  geometry::Vec2 ToFace(const geometry::Vec3& x) const {
    return {(x - origin).dot(u), (x - origin).dot(v)};
  }
  geometry::Vec3 ToWorld(const geometry::Vec2& p) const { return origin + p.x() * u + p.y() * v; }
};

// An edge line in the face frame: normal . p = offset, the normal pointing out of the face
// (away from the frame's origin, which lies inside).
struct EdgeLine {
  geometry::Vec2 normal = geometry::Vec2::UnitX();
  double offset = 0;
  int points = 0;
  double rms_m = 0;
};

// Where an imprint's contact stops (readings 1 for contact, 0 for none, anything between for a
// taxel that touched a little: no edge lies next to it): a point between each taxel in contact
// and its neighbour that reads nothing, in the face frame, with the step from it out of contact.
// The pad's outermost rows and columns give none (an edge that only clips the border would look
// like the border).
struct BoundaryPoints {
  std::vector<geometry::Vec2> points, outward;
};
BoundaryPoints BoundaryOf(const drivers::TactileImprint& imprint, const FaceFrame& face);

// The strongest line through boundary points (the Hough transform's, 2 deg and half-taxel bins,
// so that a corner gives its longer edge), refined by least squares over the points near it; or
// nothing: fewer than 4 points on the line, spread less than 3 taxels along it, or an rms
// distance from it over 0.6 taxel. Its normal points the way the points step out of contact.
std::optional<EdgeLine> StrongestEdge(const BoundaryPoints& boundary, double pitch_m);

// The edge an imprint shows: StrongestEdge(BoundaryOf(...)).
std::optional<EdgeLine> EdgeInImprint(const drivers::TactileImprint& imprint,
                                      const FaceFrame& face);

// Where two edge lines meet, or nothing when they are within 20 deg of parallel.
std::optional<geometry::Vec2> Meet(const EdgeLine& a, const EdgeLine& b);

struct FacePolygon {
  std::vector<EdgeLine> edges;  // in order around the face (counter-clockwise)
  // vertices[i] where edges[i] meets edges[i + 1] (the last with the first); nullopt where two
  // consecutive edges are too close to parallel to meet (an edge between them was missed).
  std::vector<std::optional<geometry::Vec2>> vertices;
};
// One edge per side: lines within 25 deg of each other are one side seen from several
// directions; the straightest of them (least rms — a corner under the pad fits worse) decides,
// and those within 8 deg and 3 mm of it are averaged.
FacePolygon PolygonOf(const std::vector<EdgeLine>& lines);

}  // namespace aex::knowledge_sources::tactile
