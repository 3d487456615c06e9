#include "knowledge_sources/vision/dynamic_threshold.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace aex::knowledge_sources::vision {
namespace {

// Gaussian modes of the given centres, widths and heights, plus a little ripple.
Histogram Modes(std::initializer_list<std::array<double, 3>> modes) {
  Histogram h{};
  for (int i = 0; i < 256; ++i) {
    for (const auto& m : modes) h[i] += m[2] * std::exp(-0.5 * std::pow((i - m[0]) / m[1], 2));
    h[i] += (i % 2) ? 3.0 : 0.0;  // ripple that the 1 x 3 window must flatten
  }
  return h;
}

TEST(DynamicThresholdTest, AHistogramWithThreeModesGivesTwoThresholds) {
  // The table at 70, one object at 150 and a brighter one at 210.
  const Histogram h = Modes({{70, 8, 5000}, {150, 10, 1200}, {210, 6, 800}});
  const HistogramFeatures f = DynamicThresholds(h);
  ASSERT_EQ(f.thresholds.size(), 2u);
  // Between the modes, nearer the smaller one, where the histogram is lowest.
  EXPECT_NEAR(f.thresholds[0], 110, 12);
  EXPECT_NEAR(f.thresholds[1], 185, 10);
  // The modes are found among the peaks (the ripple adds small ones in the tails).
  for (int mode : {70, 150, 210}) {
    EXPECT_TRUE(std::any_of(f.peaks.begin(), f.peaks.end(), [&](int p) {
      return std::abs(p - mode) <= 1;
    })) << mode;
  }
}

TEST(DynamicThresholdTest, ShallowOrCloseValleysAreNotThresholds) {
  // Two modes 12 grey levels apart: closer than the preset separation.
  EXPECT_TRUE(DynamicThresholds(Modes({{100, 4, 1000}, {112, 4, 1000}})).thresholds.empty());
  // Two broad modes that overlap: the dip between them is too shallow.
  EXPECT_TRUE(DynamicThresholds(Modes({{100, 20, 1000}, {140, 20, 1000}})).thresholds.empty());
  // One mode: nothing to separate.
  EXPECT_TRUE(DynamicThresholds(Modes({{90, 10, 4000}})).thresholds.empty());
  // A bimodal one as in the reference's Figure 4.1: one threshold.
  EXPECT_EQ(DynamicThresholds(Modes({{60, 10, 6000}, {170, 12, 900}})).thresholds.size(), 1u);
}

TEST(DynamicThresholdTest, HistogramCountsPixels) {
  const Histogram h = HistogramOf({0, 0, 7, 255, 7, 7});
  EXPECT_EQ(h[0], 2);
  EXPECT_EQ(h[7], 3);
  EXPECT_EQ(h[255], 1);
}

}  // namespace
}  // namespace aex::knowledge_sources::vision

#include "drivers/sim/camera.h"

namespace aex::knowledge_sources::vision {
namespace {

TEST(DynamicThresholdTest, SeparatesTheTableFromObjectsAndShadowsInScene6) {
  using namespace aex::drivers::sim;
  const std::string rules = std::string(AEX_SOURCE_DIR) + "/rules/sensor_profiles.json";
  const ProfileKeys keys = *LoadProfileKeys(rules);
  const Scene scene =
      *LoadSceneFile(std::string(AEX_SOURCE_DIR) + "/scenes/experiment-6.json", keys);
  const World world = *World::Create(scene);
  const Profiles profiles = *Profiles::Load(rules, scene);
  SimCamera camera(&world, profiles, nullptr);
  auto frame = camera.Capture();
  ASSERT_TRUE(frame.ok());
  const HistogramFeatures f = DynamicThresholds(HistogramOf(frame->image.pixels));
  // The table under full light is at 255 * 0.3 * 0.96 = 73, the objects' tops at 160-220, the
  // image beyond the table at 0 (noise clipped). A threshold falls in each gap; the shadows,
  // a small mode near 19, go with the table rather than become objects.
  auto between = [&](int lo, int hi) {
    return std::any_of(f.thresholds.begin(), f.thresholds.end(),
                       [&](int t) { return t > lo && t < hi; });
  };
  EXPECT_TRUE(between(80, 160)) << "no threshold between the table and the objects";
  EXPECT_TRUE(between(6, 67)) << "no threshold between the black surround and the table";
  EXPECT_FALSE(between(12, 30)) << "the shadows should not be split from the table";
}

}  // namespace
}  // namespace aex::knowledge_sources::vision
