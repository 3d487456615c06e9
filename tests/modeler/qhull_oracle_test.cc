// On 1,000 random convex polyhedra the clipping modeler finds the same vertex set as Qhull.
#include <gtest/gtest.h>

#include <random>

#include "../support/qhull_halfspaces.h"
#include "modeler/halfspace_modeler.h"

namespace aex::modeler {
namespace {

TEST(QhullOracleTest, SameVerticesAsQhullOnAThousandRandomPolyhedra) {
  std::mt19937 rng(2026);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  int compared = 0, total_vertices = 0;
  int skipped = 0;
  for (int trial = 0; compared < 1000; ++trial) {
    // Planes tangent to an ellipsoid of a few centimetres at a random place: 4 to 60 of them,
    // the first six roughly along the axes so that the solid is bounded.
    const Vec3 centre(0.3 * uniform(rng), 0.3 * uniform(rng), 0.1 * uniform(rng));
    const Vec3 radii(0.01 + 0.04 * uniform(rng), 0.01 + 0.04 * uniform(rng),
                     0.01 + 0.04 * uniform(rng));
    const int n = 4 + trial % 57;
    std::vector<geometry::Plane> planes;
    for (int i = 0; i < n; ++i) {
      Vec3 dir = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
      if (i < 6) {
        Vec3 axis = Vec3::Zero();
        axis[i / 2] = i % 2 ? 1.0 : -1.0;
        dir = (axis + 0.3 * dir).normalized();
      }
      // The tangent plane of the ellipsoid at the point where its normal is `dir`.
      const Vec3 scaled = radii.cwiseProduct(radii).cwiseProduct(dir);
      const Vec3 point = centre + scaled / std::sqrt(dir.dot(scaled));
      planes.push_back(*geometry::Plane::FromPointNormal(point, dir));
    }
    Model ours = BuildByClipping(ExactPlanes(planes));
    if (ours.status == ModelStatus::kUnbounded) {  // too few planes to close it
      ++skipped;
      ASSERT_LT(skipped, 100);
      continue;
    }
    ASSERT_TRUE(ours.ok()) << "trial " << trial << ": " << ours.message;
    auto theirs = aex::testing::QhullHalfspaceVertices(planes, centre);
    ASSERT_TRUE(theirs.has_value()) << "trial " << trial;
    ASSERT_EQ(ours.polyhedron.vertices.size(), theirs->size()) << "trial " << trial;
    std::vector<char> taken(theirs->size(), 0);
    for (const Vec3& v : ours.polyhedron.vertices) {
      size_t best = 0;
      double best_d = 1e9;
      for (size_t j = 0; j < theirs->size(); ++j) {
        const double d = (v - (*theirs)[j]).norm();
        if (!taken[j] && d < best_d) best_d = d, best = j;
      }
      EXPECT_LT(best_d, 1e-9) << "trial " << trial;
      taken[best] = 1;
    }
    ++compared;
    total_vertices += static_cast<int>(theirs->size());
  }
  std::printf("compared %d polyhedra, %d vertices in all (%d open sets skipped)\n", compared,
              total_vertices, skipped);
}

}  // namespace
}  // namespace aex::modeler
