#include "knowledge_sources/tactile/composite.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "flat_imprint.h"

namespace aex::knowledge_sources::tactile {
namespace {

using geometry::Pose;
using geometry::Vec2;
using geometry::Vec3;

constexpr double kPitch = aex::testing::kPadPitch;

// What the pad reads over a thin object whose footprint `inside` says, with noise.
template <typename Inside>
drivers::TactileImprint Press(const Vec2& centre, Inside inside, uint64_t seed) {
  return aex::testing::FlatImprint(centre, 0.01, inside, 0.02, seed);
}

// A bar 60 x 8 mm along x with a 16 x 16 mm head at its left end.
bool Key(const Vec2& p) {
  return (p.x() >= 0 && p.x() <= 0.06 && std::abs(p.y()) <= 0.004) ||
         (p.x() >= 0 && p.x() <= 0.016 && std::abs(p.y()) <= 0.008);
}

TEST(CompositeTest, DirectionsAreWhereTheObjectRunsOffThePad) {
  EXPECT_TRUE(Direction(0).isApprox(Vec2(0, 1)));
  EXPECT_TRUE(Direction(2).isApprox(Vec2(-1, 0)));
  EXPECT_TRUE(Direction(6).isApprox(Vec2(1, 0)));
  // A bar across the whole pad along its x: it leaves on both sides, east and west.
  drivers::TactileImprint bar = Press(
      Vec2(0, 0), [](const Vec2& p) { return std::abs(p.y()) < 0.003; }, 1);
  EXPECT_EQ(NextDirections(Normalized(bar)), (std::vector<int>{6, 2}));
  // Nothing under the pad: nothing to follow, and no reading counts.
  drivers::TactileImprint none = Press(
      Vec2(0, 0), [](const Vec2&) { return false; }, 2);
  EXPECT_TRUE(NextDirections(Normalized(none)).empty());
}

TEST(CompositeTest, RegistrationFindsNoShiftWhereTheArmWasRightAndTheShiftWhereItWasNot) {
  Composite composite(geometry::Box2(Vec2(-0.03, -0.03), Vec2(0.09, 0.03)), kPitch);
  const drivers::TactileImprint first = Normalized(Press(Vec2(0.012, 0), Key, 3));
  composite.Add(first, {0, 0});
  // Half a pad on, where the arm says.
  const drivers::TactileImprint second = Normalized(Press(Vec2(0.012 + 8 * kPitch, 0), Key, 4));
  EXPECT_EQ(composite.BestShift(second, 2), std::make_pair(0, 0));
  // The arm was two taxels off in x and one in y: the reported pose is wrong by that much, and
  // the cross-correlation puts the imprint back.
  drivers::TactileImprint off = second;
  off.base_T_pad = Pose::FromRpy(Vec3(0.012 + 10 * kPitch, kPitch, 0.01), M_PI, 0, 0);
  EXPECT_EQ(composite.BestShift(off, 3), std::make_pair(-2, -1));
}

TEST(CompositeTest, TheShapeOfAKeyFromThreePresses) {
  Composite composite(geometry::Box2(Vec2(-0.03, -0.03), Vec2(0.09, 0.03)), kPitch);
  for (int i = 0; i < 3; ++i) {
    const drivers::TactileImprint t =
        Normalized(Press(Vec2(0.012 + 8 * kPitch * i, 0), Key, 10 + i));
    composite.Add(t, composite.presses() > 0 ? composite.BestShift(t, 2) : std::make_pair(0, 0));
  }
  const ImprintShape s = ShapeOf(composite);
  const double area = 0.06 * 0.008 + 0.016 * 0.008;
  EXPECT_NEAR(s.area_m2, area, 0.2 * area);
  EXPECT_NEAR(s.length_m, 0.06, 0.003);
  EXPECT_NEAR(s.width_m, 0.016, 0.003);
  EXPECT_GE(s.outline.size(), 4u);
  EXPECT_EQ(composite.Grey().size(), static_cast<size_t>(composite.rows() * composite.cols()));
}

}  // namespace
}  // namespace aex::knowledge_sources::tactile
