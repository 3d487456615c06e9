#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "drivers/sim/arm.h"
#include "drivers/sim/camera.h"
#include "drivers/sim/range.h"
#include "geometry/angles.h"

namespace aex::drivers::sim {
namespace {

const std::string kSource = AEX_SOURCE_DIR;

// A known box 60 x 40 x 30 mm centred at (0.15, 0.15) on the table, turned 0 deg.
nlohmann::json BoxScene() {
  return nlohmann::json::parse(R"({
    "format": "aex-scene/1", "name": "box",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
    "objects": [
      {"id": "box", "shape": {"type": "box", "size": [0.06, 0.04, 0.03]},
       "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, 0]}},
      {"id": "foam", "material": "compliant", "stiffness_n_per_m": 2000,
       "shape": {"type": "box", "size": [0.05, 0.05, 0.04]},
       "pose": {"position": [0.06, 0.06, 0], "rpy_deg": [0, 0, 0]}},
      {"id": "ramp", "shape": {"type": "halfspaces", "planes": [
         [0, 0, -1, 0], [-1, 0, 0, 0], [0, -1, 0, 0], [0, 1, 0, 0.04], [0.9659, 0, 0.2588, 0.01]]},
       "pose": {"position": [0.22, 0.03, 0], "rpy_deg": [0, 0, 0]}}
    ]})");
}

struct Cell {
  explicit Cell(nlohmann::json scene_json = BoxScene()) {
    keys = *LoadProfileKeys(kSource + "/rules/sensor_profiles.json");
    Result<Scene> s = ParseScene(scene_json.dump(), "box.json", keys);
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    scene = *s;
    world = std::make_unique<World>(*World::Create(scene));
    profiles = *Profiles::Load(kSource + "/rules/sensor_profiles.json", scene);
    arm = std::make_unique<SimArm>(world.get(), profiles);
  }
  ProfileKeys keys;
  Scene scene;
  std::unique_ptr<World> world;
  Profiles profiles;
  std::unique_ptr<SimArm> arm;
};

// The flange pose that puts the laser's window `height` above (x, y), beam down.
Pose LaserAbove(const SimArm& arm, double x, double y, double height) {
  const Pose down = Pose::FromRpy(Vec3::Zero(), M_PI, 0, 0);
  const Pose mount = arm.TrueMount("range");
  const Vec3 sensor_offset = down.Rotate(mount.translation());
  return Pose(down.rotation(), Vec3(x, y, height) - sensor_offset);
}

TEST(WorldTest, RaysMeetTheKnownBoxAndTheTable) {
  Cell c;
  auto top = c.world->Cast(geometry::Ray(Vec3(0.15, 0.15, 0.5), -Vec3::UnitZ()), 1.0);
  ASSERT_TRUE(top.has_value());
  EXPECT_EQ(top->object, 0);
  EXPECT_NEAR(top->point.z(), 0.03, 1e-12);
  EXPECT_TRUE(top->normal.isApprox(Vec3::UnitZ()));
  EXPECT_NEAR(top->edge_distance_m, 0.02, 1e-12);  // 20 mm from the nearest edge (y sides)
  auto side = c.world->Cast(geometry::Ray(Vec3(0.0, 0.15, 0.01), Vec3::UnitX()), 1.0);
  ASSERT_TRUE(side.has_value());
  EXPECT_NEAR(side->point.x(), 0.12, 1e-12);
  EXPECT_TRUE(side->normal.isApprox(-Vec3::UnitX()));
  auto table = c.world->Cast(geometry::Ray(Vec3(0.28, 0.28, 0.5), -Vec3::UnitZ()), 1.0);
  ASSERT_TRUE(table.has_value());
  EXPECT_EQ(table->object, -1);
  EXPECT_NEAR(table->point.z(), 0.0, 1e-12);
}

TEST(SimCameraTest, LambertianGreyLevelsLightingAndDeterminism) {
  Cell c;
  SimCamera camera(c.world.get(), c.profiles, nullptr);
  Result<CameraFrame> f = camera.Capture();
  ASSERT_TRUE(f.ok());
  ASSERT_EQ(f->image.width, 512);
  ASSERT_EQ(f->image.height, 480);
  // Project the box's top centre with the true pose: pinhole, camera +z down.
  auto pixel_of = [&](const Vec3& x) {
    const Vec3 p = camera.true_pose().Inverse() * x;
    return std::pair<int, int>(
        static_cast<int>(f->intrinsics.fx * p.x() / p.z() + f->intrinsics.cx),
        static_cast<int>(f->intrinsics.fy * p.y() / p.z() + f->intrinsics.cy));
  };
  auto mean_around = [&](const GreyImage& img, std::pair<int, int> px) {
    double sum = 0;
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) sum += img.at(px.first + dx, px.second + dy);
    return sum / 25;
  };
  const double lit = (0.25 + 0.75 * Vec3(0.3, 0.2, 1.0).normalized().z());
  EXPECT_NEAR(mean_around(f->image, pixel_of(Vec3(0.15, 0.15, 0.03))), 255 * 0.8 * lit, 2.0);
  EXPECT_NEAR(mean_around(f->image, pixel_of(Vec3(0.28, 0.28, 0))), 255 * 0.3 * lit, 2.0);
  // The same scene and seed give the same image; another seed another noise.
  Cell again;
  EXPECT_EQ(SimCamera(again.world.get(), again.profiles, nullptr).Capture()->image.pixels,
            f->image.pixels);
  auto j = BoxScene();
  j["seed"] = 7;
  Cell other(j);
  EXPECT_NE(SimCamera(other.world.get(), other.profiles, nullptr).Capture()->image.pixels,
            f->image.pixels);
  // No light: nothing but noise.
  j = BoxScene();
  j["lighting"] = 0;
  Cell dark(j);
  Result<CameraFrame> d = SimCamera(dark.world.get(), dark.profiles, nullptr).Capture();
  double sum = 0;
  for (uint8_t g : d->image.pixels) sum += g;
  EXPECT_LT(sum / d->image.pixels.size(), 2.0);
}

TEST(SimCameraTest, UnavailableAndFailingCameras) {
  auto j = BoxScene();
  j["faults"] = nlohmann::json::parse(R"([{"sensor": "vision", "mode": "unavailable"}])");
  Cell c(j);
  SimCamera camera(c.world.get(), c.profiles, nullptr);
  EXPECT_EQ(camera.health().state, HealthState::kUnavailable);
  EXPECT_EQ(camera.Capture().status().code(), StatusCode::kUnavailable);
  j["faults"] =
      nlohmann::json::parse(R"([{"sensor": "vision", "mode": "fails_after", "actions": 1}])");
  Cell f(j);
  SimCamera failing(f.world.get(), f.profiles, nullptr);
  EXPECT_TRUE(failing.Capture().ok());
  EXPECT_EQ(failing.Capture().status().message(), "vision has failed after 1 uses");
  EXPECT_EQ(failing.health().state, HealthState::kFailed);
}

TEST(SimRangeTest, ReadingsMatchTheKnownGeometry) {
  Cell c;
  SimRange laser(c.world.get(), c.arm.get(), c.profiles);
  // 100 mm above the box top: range 100 mm, within noise, bias and quantisation.
  Result<RangeReading> r = laser.Point(LaserAbove(*c.arm, 0.15, 0.15, 0.13));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_TRUE(r->valid) << r->invalid_reason;
  EXPECT_NEAR(r->range_m, 0.10, 0.0003);
  // Where it says the point is, through the calibrated mount: within the calibration error.
  EXPECT_NEAR(r->point.z(), 0.03, 0.0015);
  // Too far and too close.
  Result<RangeReading> far = laser.Point(LaserAbove(*c.arm, 0.15, 0.15, 0.20));
  EXPECT_FALSE(far->valid);
  EXPECT_EQ(far->invalid_reason, "out of range: no return within 140 mm");
  Result<RangeReading> near = laser.Point(LaserAbove(*c.arm, 0.15, 0.15, 0.07));
  EXPECT_FALSE(near->valid);
  EXPECT_NE(near->invalid_reason.find("inside the 60 mm standoff"), std::string::npos);
  // The ramp's face leans 75 deg from horizontal: a vertical beam meets it at grazing incidence.
  Result<RangeReading> ramp = laser.Point(LaserAbove(*c.arm, 0.225, 0.05, 0.1));
  EXPECT_FALSE(ramp->valid);
  EXPECT_NE(ramp->invalid_reason.find("grazing incidence: 75"), std::string::npos)
      << ramp->invalid_reason;
}

TEST(SimRangeTest, FaultsDropoutsAndDeterminism) {
  auto j = BoxScene();
  j["faults"] =
      nlohmann::json::parse(R"([{"sensor": "range", "mode": "dropout", "probability": 1.0}])");
  Cell c(j);
  SimRange laser(c.world.get(), c.arm.get(), c.profiles);
  Result<std::vector<RangeReading>> line =
      laser.Line(LaserAbove(*c.arm, 0.13, 0.15, 0.13), LaserAbove(*c.arm, 0.17, 0.15, 0.13), 20);
  ASSERT_TRUE(line.ok()) << line.status().ToString();
  for (const auto& r : *line) EXPECT_FALSE(r.valid);
  j["faults"] =
      nlohmann::json::parse(R"([{"sensor": "range", "mode": "timeout", "probability": 1.0}])");
  Cell t(j);
  SimRange slow(t.world.get(), t.arm.get(), t.profiles);
  EXPECT_EQ(slow.Point(LaserAbove(*t.arm, 0.15, 0.15, 0.13)).status().code(),
            StatusCode::kDeadlineExceeded);
  // Same scene, same seed: the same readings.
  Cell a, b;
  SimRange la(a.world.get(), a.arm.get(), a.profiles), lb(b.world.get(), b.arm.get(), b.profiles);
  auto ra = la.Line(LaserAbove(*a.arm, 0.13, 0.15, 0.13), LaserAbove(*a.arm, 0.17, 0.15, 0.13), 50);
  auto rb = lb.Line(LaserAbove(*b.arm, 0.13, 0.15, 0.13), LaserAbove(*b.arm, 0.17, 0.15, 0.13), 50);
  ASSERT_TRUE(ra.ok() && rb.ok());
  for (size_t i = 0; i < ra->size(); ++i) EXPECT_EQ((*ra)[i].range_m, (*rb)[i].range_m);
}

TEST(SimArmTest, ReachTiltCollisionRepeatabilityAndTime) {
  Cell c;
  std::string why;
  const Pose far = Pose::FromRpy(Vec3(1.5, 0.15, 0.1), M_PI, 0, 0);
  EXPECT_FALSE(c.arm->Reachable(far, &why));
  EXPECT_NE(why.find("outside the reach of 350-1e+03 mm"), std::string::npos) << why;
  // Tilted 70 deg: beyond the 60 deg the wrist allows (the reference could not reach some faces).
  const Pose tilted = Pose::FromRpy(Vec3(0.15, 0.15, 0.12), M_PI - geometry::Radians(70), 0, 0);
  EXPECT_EQ(c.arm->MoveTo(tilted, 0.1).status().code(), StatusCode::kFailedPrecondition);
  // Through the box: a collision.
  ASSERT_TRUE(c.arm->MoveTo(Pose::FromRpy(Vec3(0.15, 0.05, 0.015), M_PI, 0, 0), 0.1).ok());
  Result<Motion> through = c.arm->MoveTo(Pose::FromRpy(Vec3(0.15, 0.25, 0.015), M_PI, 0, 0), 0.1);
  EXPECT_EQ(through.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(through.status().message().find("collision: the tool would hit an object at (0.15"),
            std::string::npos);
  // A free move: within the repeatability, and the time from distance and speed.
  const Pose target = Pose::FromRpy(Vec3(0.25, 0.25, 0.1), M_PI, 0, 0);
  const double distance = (target.translation() - c.arm->CurrentPose().translation()).norm();
  Result<Motion> m = c.arm->MoveTo(target, 0.1);
  ASSERT_TRUE(m.ok());
  EXPECT_LT(m->reached.TranslationDistance(target), 0.001);
  EXPECT_GT(m->reached.TranslationDistance(target), 0.0);
  EXPECT_NEAR(m->time_s, distance / 0.1 + 0.5, 1e-9);
}

TEST(SimArmTest, GuardedMoveOnFoamGivesWayByForceOverStiffness) {
  Cell c;
  ASSERT_TRUE(c.arm->MoveTo(Pose::FromRpy(Vec3(0.06, 0.06, 0.06), M_PI, 0, 0), 0.1).ok());
  Result<GuardedMotion> g = c.arm->GuardedMove(-Vec3::UnitZ(), 0.05, 10.0, 0.01);
  ASSERT_TRUE(g.ok());
  ASSERT_TRUE(g->contact);
  // The foam's top is at 40 mm; 10 N into 2000 N/m foam is 5 mm.
  EXPECT_NEAR(g->reached.translation().z(), 0.040 - 10.0 / 2000, 0.0003);
  EXPECT_GT(g->force_n.z(), 10.0);
}

TEST(SimArmTest, PushingPastTheThresholdDislodgesTheObject) {
  auto j = BoxScene();
  j["faults"] = nlohmann::json::parse(
      R"([{"object": "foam", "mode": "dislodge", "force_n": 5, "shift_m": [0.01, 0, 0]}])");
  Cell c(j);
  ASSERT_TRUE(c.arm->MoveTo(Pose::FromRpy(Vec3(0.06, 0.06, 0.06), M_PI, 0, 0), 0.1).ok());
  ASSERT_TRUE(c.arm->GuardedMove(-Vec3::UnitZ(), 0.05, 10.0, 0.01).ok());
  EXPECT_TRUE(c.world->offset(1).isApprox(Vec3(0.01, 0, 0)));
  EXPECT_TRUE(c.world->offset(0).isZero());
}

}  // namespace
}  // namespace aex::drivers::sim
