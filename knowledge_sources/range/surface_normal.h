// Surface normal from three or more laser points (reference section 4.2.3): Newell's method
// (eqs. 4.1-4.3) over the measured points, the normal turned to face the sensor (outward),
// and the Euler angles d and e of eqs. 4.4-4.6 that realign the beam along the normal.
//
// Pure functions; thread-safe.
#pragma once

#include <span>

#include "base/status.h"
#include "geometry/plane.h"

namespace aex::knowledge_sources::range {

// The plane through the points, its normal toward `sensor` (the side the beam came from).
// Errors: fewer than three points, or collinear ones.
Result<geometry::Plane> NormalFromPoints(std::span<const geometry::Vec3> points,
                                         const geometry::Vec3& sensor);

struct AlignmentAngles {
  double d_deg = 0;
  double e_deg = 0;
};

// Eqs. 4.4-4.6: d = 90 + atan(n_z / n_xy) (180 when n_xy = 0); e = atan(n_y / n_x), and when
// n_x = 0, -90 for n_y > 0, +90 for n_y < 0, 0 when both vanish. (The reference prints the
// last case's conditions on n_x; with n_x = 0 they can only mean n_y.)
AlignmentAngles Alignment(const geometry::Vec3& normal);

}  // namespace aex::knowledge_sources::range
