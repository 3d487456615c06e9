// Region-based segmentation of a range image into surfaces (reference section 4.2.4, after
// Besl and Jain): a 3 x 3 median filter against noise, 3 x 3 Sobel gradients, the orientation
// scalar n = atan(d_y / d_x) of eq. 4.7 with the gradient's magnitude, and region growing that
// joins neighbours whose gradient magnitude and direction stay within a small range of the
// region's (direction is ignored where the surface is nearly level, where it is undefined).
// Regions too small are dropped; the region at table height is the background.
//
// Pure functions; thread-safe.
#pragma once

#include <vector>

#include "geometry/pose.h"

namespace aex::knowledge_sources::range {

// Heights z (m) on a regular grid, row-major; NaN where there was no return. Pixel (r, c) is at
// origin + c * step_x along x and r * step_y along y (robot frame).
struct RangeImage {
  int rows = 0, cols = 0;
  double step_x_m = 0.001, step_y_m = 0.001;
  geometry::Vec2 origin = geometry::Vec2::Zero();
  std::vector<float> z;
  float at(int r, int c) const { return z[static_cast<size_t>(r) * cols + c]; }
};

struct SegmentationOptions {
  double magnitude_tolerance = 0.08;     // of the slope |grad z|, around the region's mean
  double direction_tolerance_rad = 0.2;  // of the orientation scalar, around the region's mean
  double level_slope = 0.05;             // below this slope the direction does not count
  int min_pixels = 12;
  double table_band_m = 0.0015;
};

struct SurfaceRegion {
  int label = 0;  // 1, 2, ... in the label image
  int pixels = 0;
  bool background = false;
  double mean_z = 0;
  geometry::Vec2 slope = geometry::Vec2::Zero();  // mean (dz/dx, dz/dy)
  geometry::Vec3 normal = geometry::Vec3::UnitZ();
  std::vector<geometry::Vec3> points;  // the region's pixels in the robot frame
};

struct Segmentation {
  std::vector<int> labels;  // per pixel: 0 for none (no return, or a dropped region)
  std::vector<SurfaceRegion> regions;
};

Segmentation SegmentRangeImage(const RangeImage& image, double table_z,
                               const SegmentationOptions& options = {});

}  // namespace aex::knowledge_sources::range
