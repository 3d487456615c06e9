// An independent oracle for tests and benchmarks: the vertices of a half-space intersection
// computed by Qhull (Debian's libqhull-dev, reentrant C API), in process.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "geometry/plane.h"

namespace aex::testing {

// The vertices of { x : n_i·x <= d_i for all i }, given a point strictly inside; nullopt when
// Qhull fails (it prints why to stderr).
std::optional<std::vector<geometry::Vec3>> QhullHalfspaceVertices(
    std::span<const geometry::Plane> planes, const geometry::Vec3& interior);

}  // namespace aex::testing
