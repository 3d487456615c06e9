#include "geometry/pose.h"

#include <gtest/gtest.h>

#include <cmath>

#include "geometry/frames.h"

namespace aex::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(PoseTest, RpyFollowsZyxConvention) {
  // Given yaw 90 deg only, then x maps to y.
  Pose yaw = Pose::FromRpy(Vec3::Zero(), 0, 0, kPi / 2);
  EXPECT_TRUE((yaw * Vec3(1, 0, 0)).isApprox(Vec3(0, 1, 0), 1e-12));
  // R = Rz(yaw) Ry(pitch) Rx(roll): roll is applied first.
  Pose p = Pose::FromRpy(Vec3::Zero(), kPi / 2, 0, kPi / 2);
  // Rx(90) takes y to z; Rz(90) leaves z alone.
  EXPECT_TRUE((p * Vec3(0, 1, 0)).isApprox(Vec3(0, 0, 1), 1e-12));
  // Rx(90) takes z to -y; Rz(90) takes -y to x.
  EXPECT_TRUE((p * Vec3(0, 0, 1)).isApprox(Vec3(1, 0, 0), 1e-12));
}

TEST(PoseTest, RpyRoundTrips) {
  const Vec3 angles(0.3, -0.7, 2.1);
  Pose p = Pose::FromRpy(Vec3(1, 2, 3), angles.x(), angles.y(), angles.z());
  EXPECT_TRUE(p.rpy().isApprox(angles, 1e-12));
}

TEST(PoseTest, ComposeAndInverse) {
  Pose a = Pose::FromRpy(Vec3(0.1, 0.2, 0.3), 0.1, 0.2, 0.3);
  Pose b = Pose::FromRpy(Vec3(-0.5, 0.0, 0.7), -0.4, 0.9, 1.2);
  const Vec3 x(0.3, -0.2, 0.05);
  // (a * b) x == a (b x)
  EXPECT_TRUE(((a * b) * x).isApprox(a * (b * x), 1e-12));
  EXPECT_TRUE((a * a.Inverse()).IsApprox(Pose::Identity(), 1e-12));
  EXPECT_TRUE((a.Inverse() * (a * x)).isApprox(x, 1e-12));
  EXPECT_TRUE(Pose::FromMatrix(a.matrix()).IsApprox(a, 1e-12));
}

TEST(PoseTest, RotationAngleBetweenPoses) {
  Pose a = Pose::FromRpy(Vec3::Zero(), 0, 0, 0.25);
  Pose b = Pose::FromRpy(Vec3(3, 4, 0), 0, 0, 0.75);
  EXPECT_NEAR(a.RotationAngle(b), 0.5, 1e-12);
  EXPECT_NEAR(a.TranslationDistance(b), 5.0, 1e-12);
}

TEST(FrameTreeTest, ChainsSensorFramesThroughTheFlange) {
  // Given base -> flange (moved by the arm) -> laser (fixed on the flange).
  FrameTree frames("base");
  ASSERT_TRUE(frames.Add("flange", "base", Pose::Translation(Vec3(0.1, 0.0, 0.5))).ok());
  ASSERT_TRUE(frames.Add("laser", "flange", Pose::FromRpy(Vec3(0.0, 0.02, 0.0), kPi, 0, 0)).ok());
  // The laser origin sits at flange + (0, 0.02, 0).
  Result<Pose> base_T_laser = frames.Transform("base", "laser");
  ASSERT_TRUE(base_T_laser.ok());
  EXPECT_TRUE((*base_T_laser * Vec3::Zero()).isApprox(Vec3(0.1, 0.02, 0.5), 1e-12));
  // The laser's +z looks down (roll pi).
  EXPECT_TRUE(base_T_laser->Rotate(Vec3::UnitZ()).isApprox(Vec3(0, 0, -1), 1e-12));
  // Moving the flange moves the laser with it.
  ASSERT_TRUE(frames.Set("flange", Pose::Translation(Vec3(0.2, 0.0, 0.4))).ok());
  EXPECT_TRUE(
      (*frames.Transform("base", "laser") * Vec3::Zero()).isApprox(Vec3(0.2, 0.02, 0.4), 1e-12));
  // And the reverse transform is the inverse.
  EXPECT_TRUE((*frames.Transform("laser", "base") * *frames.Transform("base", "laser"))
                  .IsApprox(Pose::Identity(), 1e-12));
}

TEST(FrameTreeTest, ErrorsNameTheFrame) {
  FrameTree frames;
  Status s = frames.Add("camera", "mount", Pose());
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_EQ(s.message(), "parent frame 'mount' of 'camera' does not exist");
  ASSERT_TRUE(frames.Add("flange", "base", Pose()).ok());
  EXPECT_EQ(frames.Add("flange", "base", Pose()).message(), "frame 'flange' already exists");
  EXPECT_EQ(frames.Transform("base", "pad").status().message(), "frame 'pad' does not exist");
}

}  // namespace
}  // namespace aex::geometry
