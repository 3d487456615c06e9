#include "modeler/fusion.h"

#include <gtest/gtest.h>

#include <random>

#include "../support/qhull_halfspaces.h"
#include "geometry/angles.h"
#include "shapes.h"

namespace aex::modeler {
namespace {

using namespace aex::modeler::testing;

// Each face of a 40 mm cube measured five times with 1 deg and 0.5 mm of noise.
std::vector<SensedPlane> NoisyCube(std::mt19937& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double sigma_n = geometry::Radians(1.0), sigma_d = 0.0005;
  std::vector<SensedPlane> out;
  for (const auto& face : Box({0, 0, 0}, {0.04, 0.04, 0.04})) {
    const Vec3 centre = Vec3(0.02, 0.02, 0.02) + 0.02 * face.normal();
    for (int k = 0; k < 5; ++k) {
      Vec3 tilt(gauss(rng), gauss(rng), gauss(rng));
      tilt -= tilt.dot(face.normal()) * face.normal();
      const Vec3 n = (face.normal() + sigma_n * tilt).normalized();
      out.push_back({n, n.dot(centre + sigma_d * gauss(rng) * face.normal()), sigma_n, sigma_d});
    }
  }
  return out;
}

TEST(FusionTest, RepeatedMeasurementsOfACubeBecomeSixSurfacesAndEightVertices) {
  std::mt19937 rng(40);
  int raw_total = 0, qhull_total = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<SensedPlane> estimates = NoisyCube(rng);
    // Unfused, every estimate is a plane: slivers and extra vertices, in Qhull and in the
    // naive triple intersection alike.
    std::vector<geometry::Plane> planes;
    for (const auto& e : estimates) planes.push_back(*geometry::Plane::Create(e.normal, e.offset));
    auto qhull = aex::testing::QhullHalfspaceVertices(planes, Vec3(0.02, 0.02, 0.02));
    ASSERT_TRUE(qhull.has_value());
    ModelOptions naive;
    naive.merge_sigmas = 0;  // no merging: the plain reference method
    Model raw = BuildByTripleIntersection(ExactPlanes(planes), naive);
    ASSERT_TRUE(raw.ok()) << raw.message;
    EXPECT_EQ(raw.polyhedron.vertices.size(), qhull->size());
    EXPECT_GT(qhull->size(), 8u);
    raw_total += static_cast<int>(raw.polyhedron.vertices.size());
    qhull_total += static_cast<int>(qhull->size());

    // Fused: six surfaces of five estimates each, and the cube's eight vertices.
    FusionOptions options;
    options.reference_point = Vec3(0.02, 0.02, 0.02);  // the object's centre, as sensed
    const std::vector<FusedPlane> fused = FusePlanes(estimates, options);
    ASSERT_EQ(fused.size(), 6u);
    for (const FusedPlane& f : fused) {
      EXPECT_EQ(f.members.size(), 5u);
      EXPECT_NEAR(f.plane.sigma_normal_rad, (geometry::Radians(1.0)) / std::sqrt(5.0), 1e-12);
    }
    std::vector<SensedPlane> surfaces;
    for (const FusedPlane& f : fused) surfaces.push_back(f.plane);
    Model model = BuildByClipping(surfaces);
    ASSERT_TRUE(model.ok());
    EXPECT_EQ(model.polyhedron.vertices.size(), 8u);
    EXPECT_EQ(BuildByTripleIntersection(surfaces).polyhedron.vertices.size(), 8u);
  }
  std::printf("unfused: %.1f vertices on average (Qhull %.1f); fused: 8\n", raw_total / 20.0,
              qhull_total / 20.0);
}

TEST(FusionTest, DifferentSurfacesStayApart) {
  const SensedPlane top{{0, 0, 1}, 0.04, 0.01, 0.0005};
  const SensedPlane tilted{Vec3(0, std::sin(0.2), std::cos(0.2)), 0.04, 0.01, 0.0005};  // 11 deg
  const SensedPlane higher{{0, 0, 1}, 0.05, 0.01, 0.0005};                              // 10 mm
  const SensedPlane opposite{{0, 0, -1}, -0.04, 0.01, 0.0005};
  EXPECT_FALSE(SameSurface(top, tilted));
  EXPECT_FALSE(SameSurface(top, higher));
  EXPECT_FALSE(SameSurface(top, opposite));
  EXPECT_TRUE(SameSurface(top, {Vec3(0, 0.01, 1).normalized(), 0.0403, 0.01, 0.0005}));
  std::vector<SensedPlane> all = {top, tilted, higher, top};
  EXPECT_EQ(FusePlanes(all).size(), 3u);
}

}  // namespace
}  // namespace aex::modeler
