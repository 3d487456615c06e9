#include "knowledge_sources/range/line_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace aex::knowledge_sources::range {
namespace {

using geometry::Vec2;

// A profile sampled every 0.5 mm: table, a 45 deg ramp up, a flat top, a ramp down, table
// again, then a round bump of 15 mm radius (an arc), then table; 0.05 mm noise.
std::vector<Vec2> FourRunsAndAnArc(std::vector<std::pair<double, double>>* runs) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.00005);
  std::vector<Vec2> p;
  auto height = [](double x) {
    if (x < 0.02) return 0.0;
    if (x < 0.04) return x - 0.02;           // ramp up (45 deg)
    if (x < 0.07) return 0.02;               // top
    if (x < 0.09) return 0.02 - (x - 0.07);  // ramp down
    if (x < 0.10) return 0.0;
    if (x < 0.13) return std::sqrt(std::max(0.0, 0.015 * 0.015 - std::pow(x - 0.115, 2)));  // arc
    return 0.0;
  };
  for (double x = 0; x <= 0.14 + 1e-9; x += 0.0005) p.emplace_back(x, height(x) + noise(rng));
  *runs = {{0, 0.02},    {0.02, 0.04}, {0.04, 0.07}, {0.07, 0.09},
           {0.09, 0.10}, {0.10, 0.13}, {0.13, 0.14}};
  return p;
}

TEST(LineFitTest, FourStraightRunsAndAnArc) {
  std::vector<std::pair<double, double>> runs;
  const auto p = FourRunsAndAnArc(&runs);
  const auto surfaces = FitProfile(p);
  int planar = 0, curved = 0;
  for (const auto& s : surfaces) (s.type == "curved" ? curved : planar)++;
  EXPECT_EQ(curved, 1);
  // The ramps and the top are planar (the table before, between and after also shows).
  EXPECT_GE(planar, 4);
  // The ramp up is found at 45 deg, the top flat, the ramp down at -45 deg.
  auto find = [&](double x) {
    for (const auto& s : surfaces) {
      if (p[s.first].x() <= x && p[s.last].x() >= x) return &s;
    }
    return static_cast<const ProfileSurface*>(nullptr);
  };
  ASSERT_NE(find(0.03), nullptr);
  EXPECT_EQ(find(0.03)->type, "planar");
  EXPECT_NEAR(find(0.03)->angle_rad, M_PI / 4, 0.02);
  EXPECT_NEAR(find(0.055)->angle_rad, 0.0, 0.02);
  EXPECT_NEAR(find(0.08)->angle_rad, -M_PI / 4, 0.02);
  ASSERT_NE(find(0.115), nullptr);
  EXPECT_EQ(find(0.115)->type, "curved");
  EXPECT_GE(find(0.115)->lines, 3);
}

TEST(LineFitTest, AStraightProfileIsOnePlane) {
  std::vector<Vec2> p;
  for (int i = 0; i < 200; ++i) p.emplace_back(0.001 * i, 0.3 * 0.001 * i);
  const auto s = FitProfile(p);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].type, "planar");
  EXPECT_NEAR(s[0].angle_rad, std::atan(0.3), 1e-9);
  EXPECT_TRUE(FitProfile({}).empty());
  EXPECT_TRUE(FitProfile({{0, 0}, {1, 1}, {2, 2}}).empty());  // fewer than four points
}

}  // namespace
}  // namespace aex::knowledge_sources::range
