#include "geometry/plane.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "geometry/angles.h"
#include "geometry/ray.h"

namespace aex::geometry {
namespace {

TEST(PlaneTest, NewellMatchesTheReferenceEquations) {
  // Three points on z = 0.05 in counter-clockwise order seen from above.
  std::vector<Vec3> pts = {{0, 0, 0.05}, {0.01, 0, 0.05}, {0, 0.01, 0.05}};
  // By hand, eqs. 4.1-4.3: n_z = sum (x_i - x_i+1)(y_i + y_i+1)
  //   = (0 - 0.01)(0 + 0) + (0.01 - 0)(0 + 0.01) + (0 - 0)(0.01 + 0) = 1e-4; n_x = n_y = 0.
  const Vec3 n = NewellNormal(pts);
  EXPECT_NEAR(n.x(), 0.0, 1e-15);
  EXPECT_NEAR(n.y(), 0.0, 1e-15);
  EXPECT_NEAR(n.z(), 1e-4, 1e-15);
  Result<Plane> p = Plane::FromPoints(pts);
  ASSERT_TRUE(p.ok());
  EXPECT_TRUE(p->normal().isApprox(Vec3(0, 0, 1), 1e-12));
  EXPECT_NEAR(p->offset(), 0.05, 1e-12);
}

TEST(PlaneTest, NewellFitsAnInclinedPlaneThroughManyNoisyPoints) {
  // A face tilted 30 deg about x, sampled on a ring of 12 points with 0.1 mm noise.
  const double tilt = geometry::Radians(30.0);
  const Vec3 normal(0, -std::sin(tilt), std::cos(tilt));
  const Vec3 u(1, 0, 0), v = normal.cross(u);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1e-4);
  std::vector<Vec3> pts;
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * M_PI * i / 12;
    pts.push_back(Vec3(0.1, 0.1, 0.03) + 0.0127 * (std::cos(a) * u + std::sin(a) * v) +
                  noise(rng) * normal);
  }
  Result<Plane> p = Plane::FromPoints(pts);
  ASSERT_TRUE(p.ok());
  // Within half a degree of truth.
  EXPECT_LT(std::acos(p->normal().dot(normal)), geometry::Radians(0.5));
  EXPECT_NEAR(p->SignedDistance(Vec3(0.1, 0.1, 0.03)), 0.0, 2e-4);
}

TEST(PlaneTest, RejectsTooFewOrCollinearPoints) {
  std::vector<Vec3> two = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_EQ(Plane::FromPoints(two).status().message(), "a plane needs three or more points, got 2");
  std::vector<Vec3> line = {{0, 0, 0}, {0.01, 0.01, 0}, {0.02, 0.02, 0}};
  EXPECT_EQ(Plane::FromPoints(line).status().code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(Plane::Create(Vec3::Zero(), 1.0).ok());
  EXPECT_FALSE(Plane::Create(Vec3(NAN, 0, 1), 1.0).ok());
}

TEST(PlaneTest, CreateNormalizes) {
  Result<Plane> p = Plane::Create(Vec3(0, 0, 2), 0.1);
  ASSERT_TRUE(p.ok());
  EXPECT_DOUBLE_EQ(p->offset(), 0.05);
  EXPECT_DOUBLE_EQ(p->SignedDistance(Vec3(0, 0, 0.07)), 0.02);
  EXPECT_DOUBLE_EQ(p->Flipped().SignedDistance(Vec3(0, 0, 0.07)), -0.02);
  EXPECT_TRUE(p->Project(Vec3(0.3, 0.2, 0.9)).isApprox(Vec3(0.3, 0.2, 0.05)));
}

TEST(PlaneTest, TransformsWithAPose) {
  // The plane z = 0.01 in a frame that is moved up 0.1 and rolled 90 deg about x.
  Plane local = *Plane::Create(Vec3::UnitZ(), 0.01);
  Pose parent_T_local = Pose::FromRpy(Vec3(0, 0, 0.1), M_PI / 2, 0, 0);
  Plane p = local.Transformed(parent_T_local);
  // Local +z becomes parent -y; the point (0, 0, 0.01) becomes (0, -0.01, 0.1).
  EXPECT_TRUE(p.normal().isApprox(Vec3(0, -1, 0), 1e-12));
  EXPECT_NEAR(p.SignedDistance(Vec3(0.5, -0.01, 0.3)), 0.0, 1e-12);
  EXPECT_NEAR(p.AngleTo(local), M_PI / 2, 1e-12);
}

TEST(RayTest, MeetsTheTablePlane) {
  // A camera 1 m up, looking down and a little sideways.
  Ray ray(Vec3(0, 0, 1), Vec3(0.1, 0, -1));
  Plane table;
  std::optional<double> t = ray.Intersect(table);
  ASSERT_TRUE(t.has_value());
  EXPECT_TRUE(ray.At(*t).isApprox(Vec3(0.1, 0, 0), 1e-12));
  // Looking up: no hit. Parallel: no hit.
  EXPECT_FALSE(Ray(Vec3(0, 0, 1), Vec3(0, 0, 1)).Intersect(table).has_value());
  EXPECT_FALSE(Ray(Vec3(0, 0, 1), Vec3(1, 0, 0)).Intersect(table).has_value());
  EXPECT_NEAR(ray.DistanceTo(Vec3(0, 0, 2)), 1.0, 1e-12);  // behind the origin
}

TEST(SegmentTest, LengthDirectionDistance) {
  Segment3 s{Vec3(0, 0, 0), Vec3(0.03, 0.04, 0)};
  EXPECT_DOUBLE_EQ(s.Length(), 0.05);
  EXPECT_TRUE(s.Direction().isApprox(Vec3(0.6, 0.8, 0)));
  EXPECT_NEAR(s.DistanceTo(Vec3(0, 0, 0.01)), 0.01, 1e-15);
  EXPECT_NEAR(s.DistanceTo(Vec3(0.06, 0.08, 0)), 0.05, 1e-15);
}

}  // namespace
}  // namespace aex::geometry
