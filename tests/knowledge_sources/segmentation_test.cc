#include "knowledge_sources/range/segmentation.h"

#include <gtest/gtest.h>

#include <random>

#include "geometry/angles.h"
#include "knowledge_sources/range/workspace_scan.h"

namespace aex::knowledge_sources::range {
namespace {

using geometry::Vec3;

// A rows x cols image 1 mm apart from z(x, y), with noise and holes where z is NaN.
template <typename F>
RangeImage MakeImage(int rows, int cols, F z, double noise, double step = 0.001) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, noise);
  RangeImage img;
  img.rows = rows;
  img.cols = cols;
  img.step_x_m = img.step_y_m = step;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c)
      img.z.push_back(static_cast<float>(z(c * step, r * step) + n(rng)));
  }
  return img;
}

double AngleDeg(const Vec3& a, const Vec3& b) {
  return geometry::Degrees(std::acos(std::min(1.0, a.normalized().dot(b.normalized()))));
}

TEST(SegmentationTest, AWedgeOnTheTableIsTwoFacesAndTheBackground) {
  // A wedge 40 mm long (x 10-50 mm), ridge along x at y = 30 mm, faces sloping 30 deg down to
  // y = 15 and 45 mm; the table elsewhere.
  const double slope = std::tan(geometry::Radians(30));
  const RangeImage img = MakeImage(
      60, 60,
      [&](double x, double y) {
        if (x < 0.01 || x > 0.05 || y < 0.015 || y > 0.045) return 0.0;
        return slope * (0.015 - std::abs(y - 0.03));
      },
      0.00005);
  const Segmentation seg = SegmentRangeImage(img, 0.0);
  int background = 0;
  std::vector<const SurfaceRegion*> faces;
  for (const SurfaceRegion& r : seg.regions) {
    if (r.background) {
      ++background;
    } else {
      faces.push_back(&r);
    }
  }
  EXPECT_GE(background, 1);
  ASSERT_EQ(faces.size(), 2u);
  // One face rises toward +y (normal tilted to -y), the other falls.
  const Vec3 n_low(0, -slope, 1), n_high(0, slope, 1);
  for (const SurfaceRegion* f : faces) {
    EXPECT_LT(std::min(AngleDeg(f->normal, n_low), AngleDeg(f->normal, n_high)), 2.0);
    EXPECT_GT(f->pixels, 300);
    EXPECT_EQ(static_cast<size_t>(f->pixels), f->points.size());
  }
  EXPECT_GT(AngleDeg(faces[0]->normal, faces[1]->normal), 50.0);
}

TEST(SegmentationTest, HolesStayUnlabelledAndDegenerateImagesGiveNothing) {
  RangeImage img = MakeImage(
      20, 20, [](double x, double) { return x < 0.01 ? NAN : 0.0; }, 0.00005);
  const Segmentation seg = SegmentRangeImage(img, 0.0);
  for (int r = 0; r < 20; ++r) {
    for (int c = 0; c < 10; ++c) EXPECT_EQ(seg.labels[r * 20 + c], 0);
  }
  ASSERT_EQ(seg.regions.size(), 1u);
  EXPECT_TRUE(seg.regions[0].background);
  EXPECT_TRUE(SegmentRangeImage(RangeImage{}, 0.0).regions.empty());
  RangeImage bad = img;
  bad.z.pop_back();  // the size does not match rows x cols
  EXPECT_TRUE(SegmentRangeImage(bad, 0.0).regions.empty());
}

TEST(WorkspaceScanTest, FindsRaisedRegionsWithTheirCentresBoxesAndHeights) {
  // A 5 mm grid over 200 x 150 mm: a 40 x 30 x 25 mm box at (50, 50) mm, a 30 x 30 x 10 mm one at
  // (150, 100) mm whose sides give no return, and a sheet 0.5 mm thick (below the threshold).
  const RangeImage img = MakeImage(
      31, 41,
      [](double x, double y) {
        if (std::abs(x - 0.05) <= 0.0201 && std::abs(y - 0.05) <= 0.0151) return 0.025;
        if (std::abs(x - 0.15) < 0.016 && std::abs(x - 0.15) > 0.014)
          return static_cast<double>(NAN);
        if (std::abs(x - 0.15) <= 0.015 && std::abs(y - 0.10) <= 0.015) return 0.01;
        if (x > 0.1 && x < 0.14 && y < 0.03) return 0.0005;
        return 0.0;
      },
      0.00005, 0.005);
  const std::vector<FoundObject> found = FindObjects(img, 0.0);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_NEAR(found[0].position.x(), 0.05, 0.001);
  EXPECT_NEAR(found[0].position.y(), 0.05, 0.001);
  EXPECT_NEAR(found[0].position.z(), 0.025, 0.0002);
  EXPECT_NEAR(found[0].bbox.Size().x(), 0.045, 0.0001);  // 9 readings 5 mm apart, half a step out
  EXPECT_NEAR(found[0].bbox.max().z(), 0.025, 0.0003);
  EXPECT_NEAR(found[0].bbox.min().z(), 0.0, 1e-12);
  EXPECT_NEAR(found[1].position.x(), 0.15, 0.001);
  EXPECT_NEAR(found[1].position.y(), 0.10, 0.001);
  EXPECT_NEAR(found[1].position.z(), 0.01, 0.0002);
  EXPECT_TRUE(FindObjects(RangeImage{}, 0.0).empty());
}

}  // namespace
}  // namespace aex::knowledge_sources::range
