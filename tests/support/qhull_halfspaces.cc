#include "qhull_halfspaces.h"

#include <cstdio>
#include <string>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace aex::testing {

std::optional<std::vector<geometry::Vec3>> QhullHalfspaceVertices(
    std::span<const geometry::Plane> planes, const geometry::Vec3& interior) {
  // Qhull's half-spaces are a·x + offset <= 0.
  std::vector<coordT> halfspaces;
  halfspaces.reserve(planes.size() * 4);
  for (const auto& p : planes) {
    halfspaces.insert(halfspaces.end(),
                      {p.normal().x(), p.normal().y(), p.normal().z(), -p.offset()});
  }
  char command[160];
  std::snprintf(command, sizeof command, "qhull H%.17g,%.17g,%.17g", interior.x(), interior.y(),
                interior.z());
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, stderr);
  const int exit_code = qh_new_qhull(qh, 4, static_cast<int>(planes.size()), halfspaces.data(),
                                     False, command, nullptr, stderr);
  std::optional<std::vector<geometry::Vec3>> out;
  if (exit_code == 0) {
    out.emplace();
    facetT* facet;
    FORALLfacets {
      // Each facet of the dual hull is a vertex of the intersection.
      if (facet->offset < -qh->MINdenom) {
        out->emplace_back(interior.x() + facet->normal[0] / -facet->offset,
                          interior.y() + facet->normal[1] / -facet->offset,
                          interior.z() + facet->normal[2] / -facet->offset);
      }
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  return out;
}

}  // namespace aex::testing
