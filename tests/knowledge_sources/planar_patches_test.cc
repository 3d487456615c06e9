// Planar patches on range images with known surfaces and the sensor's noise: a ridge, a
// square pyramid (four faces at one apex), a stepped block and a sloped top each come out as
// their faces, every normal within half a degree, and no patch takes readings from across an
// edge. The reference's gradient segmentation is run on the same images for comparison.
#include "knowledge_sources/range/planar_patches.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "geometry/angles.h"

namespace aex::knowledge_sources::range {
namespace {

using geometry::Vec3;

// A 1 mm grid over 100 x 100 mm with the table at z = 0 and noise of 0.05 mm; `height` gives
// the surface above the table at (x, y) (0 for the table).
RangeImage Image(const std::function<double(double, double)>& height, uint64_t seed = 7) {
  RangeImage im;
  im.rows = im.cols = 100;
  im.step_x_m = im.step_y_m = 0.001;
  im.origin = geometry::Vec2(0, 0);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, 0.00005);
  for (int r = 0; r < im.rows; ++r) {
    for (int c = 0; c < im.cols; ++c)
      im.z.push_back(static_cast<float>(height(c * 0.001, r * 0.001) + noise(rng)));
  }
  return im;
}

double AngleDeg(const Vec3& a, const Vec3& b) {
  return geometry::Degrees(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

// The patch whose normal is nearest `n`, and the angle to it.
const PlanarPatch* Nearest(const PatchSegmentation& s, const Vec3& n, double* angle) {
  const PlanarPatch* best = nullptr;
  *angle = 180;
  for (const PlanarPatch& p : s.patches) {
    const double a = AngleDeg(p.plane.normal(), n);
    if (a < *angle) *angle = a, best = &p;
  }
  return best;
}

int ReferenceRegions(const RangeImage& im) {
  int n = 0;
  for (const SurfaceRegion& r : SegmentRangeImage(im, 0).regions) n += !r.background;
  return n;
}

// A ridge along y at x = 50 mm: two faces sloping 30 degrees each way, 20-35 mm high.
TEST(PlanarPatchesTest, ARidgeIsTwoFacesPartedAtItsEdge) {
  const double slope = std::tan(geometry::Radians(30));
  const RangeImage im = Image([&](double x, double y) {
    if (x < 0.02 || x > 0.08 || y < 0.02 || y > 0.08) return 0.0;
    return 0.035 - slope * std::abs(x - 0.05);
  });
  const PatchSegmentation s = SegmentPlanarPatches(im, 0);
  ASSERT_EQ(s.patches.size(), 2u);
  const double t = geometry::Radians(30);
  for (const double side : {-1.0, 1.0}) {
    double angle = 0;
    const PlanarPatch* p = Nearest(s, Vec3(side * std::sin(t), 0, std::cos(t)), &angle);
    EXPECT_LT(angle, 0.5) << side;
    // Every reading of the patch is on its own side of the ridge (none averaged across).
    for (const Vec3& q : p->points) EXPECT_GT(side * (q.x() - 0.05), -0.0005) << q.transpose();
    EXPECT_LT(p->rms_m, 0.0001);
    EXPECT_GT(p->points.size(), 1000u);
  }
  std::printf("ridge: 2 patches (the reference's gradient segmentation: %d regions)\n",
              ReferenceRegions(im));
}

// A square pyramid 30 mm high on a 60 mm base: four faces meeting at the apex.
TEST(PlanarPatchesTest, APyramidIsFourFaces) {
  const RangeImage im = Image([](double x, double y) {
    const double d = std::max(std::abs(x - 0.05), std::abs(y - 0.05));
    return d > 0.03 ? 0.0 : 0.03 - d;
  });
  const PatchSegmentation s = SegmentPlanarPatches(im, 0);
  ASSERT_EQ(s.patches.size(), 4u);
  const double c = std::sqrt(0.5);
  for (const Vec3& n : {Vec3(c, 0, c), Vec3(-c, 0, c), Vec3(0, c, c), Vec3(0, -c, c)}) {
    double angle = 0;
    Nearest(s, n, &angle);
    EXPECT_LT(angle, 0.5) << n.transpose();
  }
  std::printf("pyramid: 4 patches (the reference's gradient segmentation: %d regions)\n",
              ReferenceRegions(im));
}

// A step: 20 mm high on one half, 35 mm on the other (seen from straight down the riser is not
// seen); and a top sloping 12 degrees, which is one patch, not cut into bands.
TEST(PlanarPatchesTest, TheLevelsOfAStepAndASlopedTopAreOnePatchEach) {
  const RangeImage step = Image([](double x, double y) {
    if (x < 0.02 || x > 0.08 || y < 0.02 || y > 0.08) return 0.0;
    return x < 0.05 ? 0.020 : 0.035;
  });
  const PatchSegmentation s = SegmentPlanarPatches(step, 0);
  ASSERT_EQ(s.patches.size(), 2u);
  std::vector<double> levels;
  for (const PlanarPatch& p : s.patches) {
    EXPECT_LT(AngleDeg(p.plane.normal(), Vec3::UnitZ()), 0.3);
    levels.push_back(p.plane.offset() / p.plane.normal().z());
  }
  std::sort(levels.begin(), levels.end());
  EXPECT_NEAR(levels[0], 0.020, 0.0001);
  EXPECT_NEAR(levels[1], 0.035, 0.0001);

  const double t = geometry::Radians(12);
  const RangeImage sloped = Image([&](double x, double y) {
    if (x < 0.02 || x > 0.08 || y < 0.02 || y > 0.08) return 0.0;
    return 0.02 + std::tan(t) * (y - 0.02);
  });
  const PatchSegmentation one = SegmentPlanarPatches(sloped, 0);
  ASSERT_EQ(one.patches.size(), 1u);
  EXPECT_LT(AngleDeg(one.patches[0].plane.normal(), Vec3(0, -std::sin(t), std::cos(t))), 0.3);
  EXPECT_GT(one.patches[0].points.size(), 3000u);
}

// Nothing above the table: no patch (the table is not a face of an object).
TEST(PlanarPatchesTest, TheTableAloneGivesNoPatch) {
  EXPECT_TRUE(SegmentPlanarPatches(Image([](double, double) { return 0.0; }), 0).patches.empty());
  RangeImage empty;
  EXPECT_TRUE(SegmentPlanarPatches(empty, 0).patches.empty());
}

// The table read 0.25 m out from the frame's origin, tilted 0.4 deg by the pose error of the
// image: its plane's offset over the origin is 1.7 mm, but where it was read it is within a
// third of a millimetre of the table, so it is the table still; a plate 3 mm thick read there
// is a patch.
TEST(PlanarPatchesTest, TheTableTiltedFarFromTheOriginIsTheTableStill) {
  const double slope = std::tan(geometry::Radians(0.4));
  const auto far_out = [](RangeImage im) {
    im.origin = geometry::Vec2(0.2, 0.1);
    return im;
  };
  const PatchSegmentation table =
      SegmentPlanarPatches(far_out(Image([&](double x, double) { return slope * (x - 0.05); })), 0);
  EXPECT_TRUE(table.patches.empty()) << table.patches.front().plane.offset();
  const PatchSegmentation plate = SegmentPlanarPatches(
      far_out(Image([&](double x, double) { return 0.003 + slope * (x - 0.05); })), 0);
  ASSERT_EQ(plate.patches.size(), 1u);
  EXPECT_TRUE(IsTablePatch(plate.patches[0], 0.003, 0.0015, 0.999));
  EXPECT_FALSE(IsTablePatch(plate.patches[0], 0, 0.0015, 0.999));
}

}  // namespace
}  // namespace aex::knowledge_sources::range
