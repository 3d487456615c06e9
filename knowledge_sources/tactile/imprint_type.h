// What one imprint says of the surface under the pad (section 4.3's surface type by touch): the
// pad flat on a face shows contact everywhere (flat), contact bounded by one straight line (an
// edge of the face under the pad), by two lines that meet (a corner: the face's own, or the
// inner corner of an L-shaped face), or readings that rise and fall across the contact as no
// plane does (curved: a cylinder or a sphere carries the press on a line or a spot).
//
// Pure functions; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "drivers/devices.h"
#include "geometry/pose.h"

namespace aex::knowledge_sources::tactile {

struct ImprintType {
  std::string kind;  // "none", "flat", "edge", "corner", "curved"
  // The boundary lines in the pad's frame (metres from its centre): a point on each and its
  // direction; one for an edge, two for a corner.
  struct Line {
    geometry::Vec2 point, direction;
    int points = 0;
  };
  std::vector<Line> lines;
  double angle_deg = 0;  // a corner's: between its two lines (0..90)
  // The readings lie on a plane over the pad (a flat face, the pad perhaps a little tilted on
  // it): with "curved", a flat face with a curved outline (a disc's, a peg's top) rather than a
  // curved face.
  bool flat_readings = false;
  std::string why;
};

// `imprint` as read (any scale: it is normalized by its largest reading).
ImprintType ClassifyImprint(const drivers::TactileImprint& imprint);

}  // namespace aex::knowledge_sources::tactile
