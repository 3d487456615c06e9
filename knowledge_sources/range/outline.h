// An object's outline seen from above, from the points measured on it, split into the straight
// sides under which its side faces should stand (range.side_surfaces): the convex hull of the
// points (x, y; geometry::ConvexHull), its edges grouped into runs that keep within `max_turn_deg`
// of the run's direction, each run a side with the least-squares direction of its vertices. Sides
// shorter than `min_length_m` (a corner the hull cut between scan lines: up to 9 mm with lines 6.35
// mm apart both ways) are left out.
//
// The walls inside that outline (a U's channel, a step, a notch) come from the jumps in height
// along the downward scan lines: `LineSteps` finds them on one line, `WallsFromSteps` puts the
// jumps of all lines that lie on one straight line in plan, all stepping down to the same side,
// together as one wall.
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

// A jump in height between two neighbouring readings of a downward scan line (dropouts between
// them allowed): a face too steep for the beam stands there, facing the low side.
struct HeightStep {
  geometry::Vec2 at;      // in plan, half-way between the two readings
  geometry::Vec2 toward;  // unit, along the line from the high reading to the low one
  double high_z = 0, low_z = 0;
};

// `heights`: (distance along the line, z) of the line's valid readings in order, `points` the
// same readings in the robot frame. A jump of at least `min_jump_m` between readings at most
// `max_gap_m` apart along the line is a step.
std::vector<HeightStep> LineSteps(const std::vector<geometry::Vec2>& heights,
                                  const std::vector<geometry::Vec3>& points,
                                  double min_jump_m = 0.004, double max_gap_m = 0.008);

// A wall: steps on one straight line in plan (within `tolerance_m`), each stepping down to the
// same side, none more than `max_spacing_m` from the next along it.
struct Wall {
  geometry::Vec2 a, b;     // its ends, the outermost steps brought onto the fitted line
  geometry::Vec2 outward;  // unit, toward the low side: the face's outward normal in plan
  double length_m = 0;
  double top_z = 0;    // the mean height above the steps
  double floor_z = 0;  // the mean height below them
  int steps = 0;
  geometry::Vec2 Middle() const { return 0.5 * (a + b); }
};

// Greedy: the line through two steps that gathers the most steps (the closer, the better),
// refined by least squares through what it gathered, becomes a wall; its steps are taken out,
// and so on while a line gathers `min_steps`. A step joins a line only if it steps
// down across it (its direction at least 12 deg from the line's).
std::vector<Wall> WallsFromSteps(const std::vector<HeightStep>& steps, int min_steps = 2,
                                 double tolerance_m = 0.0008, double max_spacing_m = 0.012);

}  // namespace aex::knowledge_sources::range
