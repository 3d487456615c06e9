// An object's outline seen from above, from the points measured on it, split into the straight
// sides under which its side faces should stand (range.side_surfaces): the convex hull of the
// points (x, y; geometry::ConvexHull), its edges grouped into runs that keep within `max_turn_deg`
// of the run's direction, each run a side with the least-squares direction of its vertices. Sides
// shorter than `min_length_m` (a corner the hull cut between scan lines: up to 9 mm with lines 6.35
// mm apart both ways) are left out.
//
// Pure functions; thread-safe.
#pragma once

#include <vector>

#include "geometry/polygon.h"

namespace aex::knowledge_sources::range {

struct OutlineSide {
  geometry::Vec2 a, b;       // its ends, counter-clockwise about the outline
  geometry::Vec2 direction;  // unit, from a toward b
  geometry::Vec2 outward;    // unit, away from the object
  double length_m = 0;
  geometry::Vec2 Middle() const { return 0.5 * (a + b); }
};

std::vector<OutlineSide> OutlineSides(const std::vector<geometry::Vec2>& hull,
                                      double min_length_m = 0.010, double max_turn_deg = 15.0);

}  // namespace aex::knowledge_sources::range
