#include "knowledge_sources/range/surface_normal.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "drivers/sim/range.h"
#include "geometry/angles.h"

namespace aex::knowledge_sources::range {
namespace {

using geometry::Pose;
using geometry::Vec3;

TEST(SurfaceNormalTest, AlignmentAnglesOfEquations44To46) {
  AlignmentAngles up = Alignment(Vec3(0, 0, 1));
  EXPECT_DOUBLE_EQ(up.d_deg, 180.0);
  EXPECT_DOUBLE_EQ(up.e_deg, 0.0);
  EXPECT_NEAR(Alignment(Vec3(1, 0, 0)).d_deg, 90.0, 1e-12);
  EXPECT_NEAR(Alignment(Vec3(1, 0, 0)).e_deg, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(Alignment(Vec3(0, 1, 0)).e_deg, -90.0);
  EXPECT_DOUBLE_EQ(Alignment(Vec3(0, -1, 0)).e_deg, 90.0);
  const AlignmentAngles oblique = Alignment(Vec3(0.5, 0.5, std::sqrt(0.5)));
  EXPECT_NEAR(oblique.d_deg, 135.0, 1e-9);
  EXPECT_NEAR(oblique.e_deg, 45.0, 1e-9);
}

TEST(SurfaceNormalTest, NewellNormalFacesTheSensor) {
  const std::vector<Vec3> pts = {{0, 0, 0.03}, {0.01, 0, 0.03}, {0, 0.01, 0.03}};
  Result<geometry::Plane> above = NormalFromPoints(pts, Vec3(0, 0, 0.2));
  ASSERT_TRUE(above.ok());
  EXPECT_TRUE(above->normal().isApprox(Vec3(0, 0, 1)));
  Result<geometry::Plane> below = NormalFromPoints(pts, Vec3(0, 0, -0.2));
  EXPECT_TRUE(below->normal().isApprox(Vec3(0, 0, -1)));
  const std::vector<Vec3> line = {{0, 0, 0}, {0.01, 0, 0}, {0.02, 0, 0}};
  EXPECT_NE(NormalFromPoints(line, Vec3(0, 0, 1))
                .status()
                .message()
                .find("surface normal: the points are collinear"),
            std::string::npos);
}

// Three simulated laser points within +-0.5 in on a face tilted up to 45 deg: the normal within
// 0.5 deg of the truth (the laser's accuracy in rules/costs.json), averaged over many faces.
TEST(SurfaceNormalTest, ThreeLaserPointsOnTiltedFacesOfTheSimulator) {
  using namespace aex::drivers::sim;
  const std::string rules = std::string(AEX_SOURCE_DIR) + "/rules/sensor_profiles.json";
  const ProfileKeys keys = *LoadProfileKeys(rules);
  double worst = 0, sum = 0;
  int n = 0;
  for (double tilt_deg : {0.0, 15.0, 30.0, 45.0}) {
    for (double yaw_deg : {0.0, 40.0, 120.0, 250.0}) {
      // A wide slab whose top leans tilt_deg, turned yaw_deg about z.
      const double t = geometry::Radians(tilt_deg);
      char text[1024];
      std::snprintf(text, sizeof text, R"({"format": "aex-scene/1", "name": "tilt",
        "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
        "objects": [{"id": "slab", "shape": {"type": "halfspaces", "planes": [
          [0,0,-1,0], [-1,0,0,0.06], [1,0,0,0.06], [0,-1,0,0.06], [0,1,0,0.06], [%.12f,0,%.12f,%.12f]]},
          "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, %g]}}]})",
                    std::sin(t), std::cos(t), 0.07 * std::cos(t), yaw_deg);
      const Scene scene = *ParseScene(text, "tilt.json", keys);
      World world = *World::Create(scene);
      const Profiles profiles = *Profiles::Load(rules, scene);
      SimArm arm(&world, profiles);
      SimRange laser(&world, &arm, profiles);
      const double yaw = geometry::Radians(yaw_deg);
      const Vec3 truth =
          Vec3(std::sin(t) * std::cos(yaw), std::sin(t) * std::sin(yaw), std::cos(t));
      // Three points: the centre and two 12.7 mm (0.5 in) away, beam straight down.
      std::vector<Vec3> points;
      const Pose down = Pose::FromRpy(Vec3::Zero(), M_PI, 0, 0);
      const Vec3 offset = down.Rotate(arm.TrueMount("range").translation());
      for (const Vec3& at : {Vec3(0.15, 0.15, 0), Vec3(0.1627, 0.15, 0), Vec3(0.15, 0.1627, 0)}) {
        // 100 mm above the surface below.
        const double z =
            0.07 -
            std::tan(t) * ((at - Vec3(0.15, 0.15, 0)).dot(Vec3(std::cos(yaw), std::sin(yaw), 0)));
        auto r = laser.Point(Pose(down.rotation(), Vec3(at.x(), at.y(), z + 0.1) - offset));
        ASSERT_TRUE(r.ok()) << r.status().ToString();
        if (r->valid) points.push_back(r->point);
      }
      if (points.size() < 3) continue;  // a dropout: the mechanism would measure again
      Result<geometry::Plane> p = NormalFromPoints(points, Vec3(0.15, 0.15, 0.3));
      ASSERT_TRUE(p.ok());
      const double err = geometry::Degrees(std::acos(std::min(1.0, p->normal().dot(truth))));
      worst = std::max(worst, err);
      sum += err;
      ++n;
    }
  }
  ASSERT_GT(n, 10);
  std::printf("three-point normals: mean error %.3f deg, worst %.3f deg over %d faces\n", sum / n,
              worst, n);
  EXPECT_LT(sum / n, 0.5);
  EXPECT_LT(worst, 0.5);
}

}  // namespace
}  // namespace aex::knowledge_sources::range
