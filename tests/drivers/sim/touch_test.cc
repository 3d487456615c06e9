#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "drivers/sim/workcell.h"
#include "geometry/angles.h"

namespace aex::drivers::sim {
namespace {

const std::string kSource = AEX_SOURCE_DIR;

// A rigid box 60 x 40 x 30 mm centred at (0.15, 0.15) and a ramp whose face leans 75 deg.
struct Cell {
  Cell() {
    const auto j = nlohmann::json::parse(R"({
      "format": "aex-scene/1", "name": "touch",
      "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
      "objects": [
        {"id": "box", "shape": {"type": "box", "size": [0.06, 0.04, 0.03]},
         "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, 0]}},
        {"id": "ramp", "shape": {"type": "halfspaces", "planes": [
           [0, 0, -1, 0], [-1, 0, 0, 0], [0, -1, 0, 0], [0, 1, 0, 0.04], [0.9659258, 0, 0.2588190, 0.01]]},
         "pose": {"position": [0.22, 0.03, 0], "rpy_deg": [0, 0, 0]}}],
      "sensors": {"tactile": {"noise": 0.0}, "force": {"noise_n": 0.0}}})");
    const std::string profiles_path = kSource + "/rules/sensor_profiles.json";
    cell = std::move(*Workcell::Open(
        *ParseScene(j.dump(), "touch.json", *LoadProfileKeys(profiles_path)), profiles_path));
    world = cell->world.get();
    arm = cell->arm.get();
    pad = cell->pad.get();
    wrist = cell->wrist.get();
  }
  // The flange pose that holds the pad (tool down, tilted `tilt_deg` about x) with its centre
  // 2 mm above (x, y, z).
  Pose PadAt(double x, double y, double z, double tilt_deg = 0) const {
    const Pose down = Pose::FromRpy(Vec3::Zero(), M_PI + geometry::Radians(tilt_deg), 0, 0);
    const Vec3 offset = down.Rotate(arm->TrueMount("tactile").translation());
    return Pose(down.rotation(), Vec3(x, y, z + 0.002) - offset);
  }
  std::unique_ptr<Workcell> cell;
  World* world = nullptr;
  SimArm* arm = nullptr;
  SimTactilePad* pad = nullptr;
  SimForceTorque* wrist = nullptr;
};

double MeanColumns(const TactileImprint& t, int c0, int c1) {
  double s = 0;
  int n = 0;
  for (int r = 0; r < t.rows; ++r)
    for (int c = c0; c <= c1; ++c) s += t.pressure[r * t.cols + c], ++n;
  return s / n;
}

double MeanRows(const TactileImprint& t, int r0, int r1) {
  double s = 0;
  int n = 0;
  for (int r = r0; r <= r1; ++r)
    for (int c = 0; c < t.cols; ++c) s += t.pressure[r * t.cols + c], ++n;
  return s / n;
}

TEST(SimTactileTest, FlatContactPressesEveryTaxelEvenly) {
  Cell c;
  Result<TactileImprint> t = c.pad->Press(c.PadAt(0.15, 0.15, 0.03), 20.0);
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->rows, 10);
  EXPECT_EQ(t->cols, 16);
  EXPECT_NEAR(t->force_n, 20.0, 0.01);
  const double mean = MeanColumns(*t, 0, 15);
  EXPECT_GT(mean, 0.1);
  for (float p : t->pressure) EXPECT_NEAR(p, mean, 0.02);  // repeatability error only
}

TEST(SimTactileTest, AnEdgeUnderThePadShowsAsAStep) {
  Cell c;
  // The box's -x edge is at x = 0.12; the pad's columns run along +x, 2.54 mm apart, centred.
  Result<TactileImprint> t = c.pad->Press(c.PadAt(0.12, 0.15, 0.03), 10.0);
  ASSERT_TRUE(t.ok());
  EXPECT_GT(MeanColumns(*t, 9, 15), 0.2);   // over the box
  EXPECT_LT(MeanColumns(*t, 0, 6), 0.001);  // over nothing
  // A corner: only one quadrant. Pad rows run along -y (tool down): taxel (r, c) sits at
  // x = 0.12 + (c - 7.5) pitch, y = 0.13 - (r - 4.5) pitch, so rows 0-4 and columns 8-15 are
  // over the box.
  Result<TactileImprint> k = c.pad->Press(c.PadAt(0.12, 0.13, 0.03), 10.0);
  ASSERT_TRUE(k.ok());
  double on = 0, off = 0;
  for (int r = 0; r < 10; ++r) {
    for (int col = 0; col < 16; ++col) {
      const double p = k->pressure[r * 16 + col];
      (r <= 4 && col >= 8 ? on : off) += p;
    }
  }
  EXPECT_GT(on / 40, 0.2);
  EXPECT_LT(off / 120, 0.05);
}

TEST(SimTactileTest, DeadTaxelsStayAtZero) {
  Cell c;
  nlohmann::json j = nlohmann::json::parse(R"({
      "format": "aex-scene/1", "name": "dead",
      "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]},
      "objects": [{"id": "box", "shape": {"type": "box", "size": [0.06, 0.04, 0.03]},
                   "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, 0]}}],
      "faults": [{"sensor": "tactile", "mode": "dead_taxels", "fraction": 0.25}]})");
  const ProfileKeys keys = *LoadProfileKeys(kSource + "/rules/sensor_profiles.json");
  Scene scene = *ParseScene(j.dump(), "dead.json", keys);
  World world = *World::Create(scene);
  Profiles profiles = *Profiles::Load(kSource + "/rules/sensor_profiles.json", scene);
  SimArm arm(&world, profiles);
  SimTactilePad pad(&world, &arm, profiles);
  Result<TactileImprint> t = pad.Press(c.PadAt(0.15, 0.15, 0.03), 20.0);
  ASSERT_TRUE(t.ok());
  int dead = 0;
  for (float p : t->pressure) dead += p == 0.0f;
  // About a quarter of 160, the same ones every press.
  EXPECT_GT(dead, 20);
  EXPECT_LT(dead, 60);
  Result<TactileImprint> again = pad.Press(c.PadAt(0.15, 0.15, 0.03), 20.0);
  for (size_t i = 0; i < t->pressure.size(); ++i)
    EXPECT_EQ(t->pressure[i] == 0.0f, again->pressure[i] == 0.0f);
  EXPECT_EQ(pad.health().state, HealthState::kDegraded);
}

TEST(SimTactileTest, ATiltedPadTouchesAlongOneSide) {
  Cell c;
  Result<TactileImprint> t = c.pad->Press(c.PadAt(0.15, 0.15, 0.03, 3.0), 5.0);
  ASSERT_TRUE(t.ok());
  const double first = MeanRows(*t, 0, 2), last = MeanRows(*t, 7, 9);
  EXPECT_GT(std::max(first, last), 0.1);
  EXPECT_LT(std::min(first, last), 0.001);
}

TEST(SimForceTorqueTest, ForceAlongTheNormalOnAFlatTopWithUncalibratedScale) {
  Cell c;
  ASSERT_TRUE(c.arm->MoveTo(Pose::FromRpy(Vec3(0.15, 0.15, 0.05), M_PI, 0, 0), 0.1).ok());
  ASSERT_TRUE(c.arm->GuardedMove(-Vec3::UnitZ(), 0.05, 8.0, 0.01).ok());
  const Vec3 f = c.wrist->TrueForce();
  EXPECT_GT(f.z(), 8.0);
  EXPECT_NEAR(f.normalized().z(), 1.0, 1e-9);
  Result<Wrench> w = c.wrist->Read();
  ASSERT_TRUE(w.ok());
  // The sensor looks down (its z is the robot's -z) and over-reads z by its scale of 1.02.
  EXPECT_NEAR(w->force_n.z() / -f.z(), 1.02, 1e-9);
}

TEST(SimForceTorqueTest, FrictionTiltsTheForceOnASlopeByAtanMu) {
  Cell c;
  // Above the ramp's face at y = 0.05, pushed straight down: the tool slides down the slope.
  const double x = 0.22 + (0.01 - 0.2588190 * 0.01) / 0.9659258;  // the face at z = 0.01
  ASSERT_TRUE(c.arm->MoveTo(Pose::FromRpy(Vec3(x, 0.05, 0.03), M_PI, 0, 0), 0.1).ok());
  Result<GuardedMotion> g = c.arm->GuardedMove(-Vec3::UnitZ(), 0.04, 5.0, 0.01);
  ASSERT_TRUE(g.ok());
  const Vec3 f = c.wrist->TrueForce();
  ASSERT_GT(f.norm(), 0.0);
  const Vec3 normal(0.9659258, 0, 0.2588190);
  const double tilt = std::acos(f.normalized().dot(normal.normalized()));
  EXPECT_NEAR(tilt, std::atan(0.3), 0.01);
  // The sideways part of the force turns the wrist sensor, 30 mm behind the tool tip.
  Result<Wrench> w = c.wrist->Read();
  ASSERT_TRUE(w.ok());
  const double sideways = std::hypot(f.x(), f.y());
  EXPECT_NEAR(w->torque_nm.norm(), 0.03 * sideways, 0.01);
}

}  // namespace
}  // namespace aex::drivers::sim
