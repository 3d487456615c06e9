// The statics of a push, the calibration fit and the force normal, on readings made up from
// known factors, friction and normals.
#include "knowledge_sources/force/force_normal.h"

#include <gtest/gtest.h>

#include <random>

#include "geometry/angles.h"

namespace aex::knowledge_sources::force {
namespace {

double AngleDeg(const Vec3& a, const Vec3& b) { return geometry::Degrees(AngleBetween(a, b)); }

// The reading a wrist with `scale` gives for the push, held with the tool rolled `roll` about
// the push axis, with `noise` per axis on a 10 N reading.
ForceSample Reading(const Vec3& n, const Vec3& axis, double roll, double mu, const Vec3& scale,
                    double noise, std::mt19937_64* rng) {
  ForceSample s;
  s.axis = axis;
  s.normal = n;
  s.base_R_sensor =
      Eigen::AngleAxisd(roll, axis) * Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), axis);
  std::normal_distribution<double> g(0.0, noise);
  const Vec3 local = s.base_R_sensor.conjugate() * (10.0 * Reaction(n, axis, mu));
  s.raw = scale.cwiseProduct(local) + Vec3(g(*rng), g(*rng), g(*rng));
  return s;
}

Vec3 Slope(double slope_deg, double azimuth_deg) {
  const double s = geometry::Radians(slope_deg), a = geometry::Radians(azimuth_deg);
  return Vec3(std::sin(s) * std::cos(a), std::sin(s) * std::sin(a), std::cos(s));
}

TEST(ForceStaticsTest, AVerticalPushOnASlopeReadsTiltedByTheFrictionAngleOrStraightUp) {
  const double mu = 0.3, friction_deg = geometry::Degrees(std::atan(mu));  // 16.7 deg
  const Vec3 down = -Vec3::UnitZ();
  // Steeper than the friction angle: the tool slides and the reaction leans toward the push.
  const Vec3 steep = Slope(40, 30);
  EXPECT_NEAR(AngleDeg(Reaction(steep, down, mu), steep), friction_deg, 1e-9);
  EXPECT_NEAR(AngleDeg(Reaction(steep, down, mu), Vec3::UnitZ()), 40 - friction_deg, 1e-9);
  // Within the cone the tool sticks: the reaction is the push, whatever the face.
  EXPECT_NEAR(AngleDeg(Reaction(Slope(12, 200), down, mu), Vec3::UnitZ()), 0, 1e-9);
  // Turned back by the friction angle, a sliding push's reaction is the normal again; a push
  // that stuck tells nothing.
  const std::optional<Vec3> back =
      NormalFromReaction(Reaction(steep, down, mu), down, mu, geometry::Radians(1));
  ASSERT_TRUE(back.has_value());
  EXPECT_LT(AngleDeg(*back, steep), 1e-6);
  EXPECT_FALSE(
      NormalFromReaction(Reaction(Slope(12, 200), down, mu), down, mu, geometry::Radians(1)));
}

TEST(ForceCalibrationTest, RecoversTheScaleFactorsAndTheFrictionFromTenFaces) {
  std::mt19937_64 rng(7);
  const Vec3 scale(1.04, 0.97, 1.02);
  const double mu = 0.3;
  std::vector<ForceSample> samples;
  for (int face = 0; face < 10; ++face) {
    const Vec3 n = Slope(10 + 7 * face, 37 * face);
    for (const auto& [tilt, azimuth, roll] :
         {std::tuple{25.0, 0.0, 0.0}, std::tuple{40.0, 180.0, 90.0}, std::tuple{32.0, 90.0, 0.0}}) {
      const Vec3 axis = TiltedPush(n, geometry::Radians(tilt), geometry::Radians(azimuth));
      samples.push_back(Reading(n, axis, geometry::Radians(roll), mu, scale, 0.02, &rng));
    }
  }
  Result<ForceCalibration> c = Calibrate(samples, 10);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  // Directions give the factors relative to z's.
  EXPECT_NEAR(c->scale.x(), scale.x() / scale.z(), 0.01);
  EXPECT_NEAR(c->scale.y(), scale.y() / scale.z(), 0.01);
  EXPECT_NEAR(c->friction_mu, mu, 0.01);
  EXPECT_LT(geometry::Degrees(c->residual_rad), 0.3);
  EXPECT_EQ(c->samples, 30);

  // Corrected, four pushes from four sides give a fresh face's normal; uncorrected (the
  // reference's use: the force of a push taken as the normal) it is off by the friction angle.
  const Vec3 n = Slope(35, 250);
  std::vector<ForceSample> pushes;
  for (double azimuth : {0.0, 90.0, 180.0, 270.0}) {
    const Vec3 axis = TiltedPush(n, geometry::Radians(30), geometry::Radians(azimuth));
    pushes.push_back(Reading(n, axis, geometry::Radians(azimuth), mu, scale, 0.02, &rng));
  }
  const std::optional<Vec3> f = ForceNormal(pushes, *c);
  ASSERT_TRUE(f.has_value());
  EXPECT_LT(AngleDeg(*f, n), 0.5);
  EXPECT_GT(AngleDeg(CorrectedReaction(pushes[0], ForceCalibration{}), n), 15);
}

TEST(ForceCalibrationTest, PushesThatCannotTellTheFactorsApartAreRefusedWithWhy) {
  std::mt19937_64 rng(3);
  std::vector<ForceSample> few;
  for (int i = 0; i < 4; ++i) {
    const Vec3 n = Slope(30, 90 * i);
    few.push_back(Reading(n, TiltedPush(n, 0.5, 0), 0, 0.3, Vec3::Ones(), 0.01, &rng));
  }
  Result<ForceCalibration> c = Calibrate(few, 10);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("at least 10 pushes"), std::string::npos);

  // Every push along its face's normal: the reaction is the push, no x or y part.
  std::vector<ForceSample> straight;
  for (int i = 0; i < 12; ++i) {
    const Vec3 n = Slope(5 * i, 30 * i);
    straight.push_back(Reading(n, -n, 0, 0.3, Vec3::Ones(), 0.01, &rng));
  }
  c = Calibrate(straight, 10);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("do not tell the scale factors apart"), std::string::npos)
      << c.status().message();
}

}  // namespace
}  // namespace aex::knowledge_sources::force
