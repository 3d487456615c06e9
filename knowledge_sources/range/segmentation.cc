#include "knowledge_sources/range/segmentation.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace aex::knowledge_sources::range {

Segmentation SegmentRangeImage(const RangeImage& image, double table_z,
                               const SegmentationOptions& o) {
  Segmentation out;
  const int rows = image.rows, cols = image.cols;
  out.labels.assign(static_cast<size_t>(rows) * cols, 0);
  if (rows < 3 || cols < 3 || image.z.size() != out.labels.size()) return out;

  // Holes (no return) take the nearest valid value along their row for filtering only; they
  // stay unlabelled.
  cv::Mat z(rows, cols, CV_32F);
  std::vector<uint8_t> valid(out.labels.size(), 0);
  for (int r = 0; r < rows; ++r) {
    float last = std::numeric_limits<float>::quiet_NaN();
    for (int c = 0; c < cols; ++c) {
      const float v = image.at(r, c);
      if (std::isfinite(v)) {
        valid[static_cast<size_t>(r) * cols + c] = 1;
        last = v;
      }
      z.at<float>(r, c) = v;
    }
    // Fill forward then backward.
    for (int c = 0; c < cols; ++c) {
      float& v = z.at<float>(r, c);
      if (std::isfinite(v))
        last = v;
      else if (std::isfinite(last))
        v = last;
    }
    last = std::numeric_limits<float>::quiet_NaN();
    for (int c = cols - 1; c >= 0; --c) {
      float& v = z.at<float>(r, c);
      if (std::isfinite(v))
        last = v;
      else
        v = std::isfinite(last) ? last : static_cast<float>(table_z);
    }
  }
  cv::Mat smooth, dx, dy;
  cv::medianBlur(z, smooth, 3);
  // Sobel sums 8 differences over two pixel steps: divide by 8 step to get a slope.
  cv::Sobel(smooth, dx, CV_32F, 1, 0, 3, 1.0 / (8.0 * image.step_x_m));
  cv::Sobel(smooth, dy, CV_32F, 0, 1, 3, 1.0 / (8.0 * image.step_y_m));

  // Each pixel's slope magnitude and orientation (eq. 4.7), once.
  const size_t n = out.labels.size();
  std::vector<float> magnitude(n), direction(n);
  for (size_t i = 0; i < n; ++i) {
    const float gx = dx.ptr<float>()[i], gy = dy.ptr<float>()[i];
    magnitude[i] = std::hypot(gx, gy);
    direction[i] = std::atan2(gy, gx);
  }
  const double cos_tolerance = std::cos(o.direction_tolerance_rad);
  std::vector<int> provisional(n, 0);
  std::vector<SurfaceRegion> grown;
  std::vector<int> queue;
  for (int seed = 0; seed < rows * cols; ++seed) {
    if (!valid[seed] || provisional[seed] != 0) continue;
    SurfaceRegion region;
    region.label = static_cast<int>(grown.size()) + 1;
    double sum_mag = 0, sum_cos = 0, sum_sin = 0, sum_gx = 0, sum_gy = 0, sum_z = 0;
    int level = 0;
    auto add = [&](int i) {
      provisional[i] = region.label;
      const float gx = dx.ptr<float>()[i], gy = dy.ptr<float>()[i];
      const double mag = magnitude[i];
      sum_mag += mag;
      if (mag >= o.level_slope) {
        sum_cos += gx / mag;
        sum_sin += gy / mag;
      } else {
        ++level;
      }
      sum_gx += gx;
      sum_gy += gy;
      sum_z += smooth.ptr<float>()[i];
      ++region.pixels;
      queue.push_back(i);
    };
    add(seed);
    while (!queue.empty()) {
      const int i = queue.back();
      queue.pop_back();
      const int r = i / cols, c = i % cols;
      const int nbr[4][2] = {{r - 1, c}, {r + 1, c}, {r, c - 1}, {r, c + 1}};
      for (const auto& rc : nbr) {
        if (rc[0] < 0 || rc[0] >= rows || rc[1] < 0 || rc[1] >= cols) continue;
        const int j = rc[0] * cols + rc[1];
        if (!valid[j] || provisional[j] != 0) continue;
        const double mag = magnitude[j];
        const double mean_mag = sum_mag / region.pixels;
        if (std::abs(mag - mean_mag) > o.magnitude_tolerance) continue;
        const bool region_level = level * 2 > region.pixels;
        if (mag >= o.level_slope && !region_level) {
          // The angle to the region's mean orientation, by its cosine.
          const double dot = sum_cos * std::cos(direction[j]) + sum_sin * std::sin(direction[j]);
          if (dot < cos_tolerance * std::hypot(sum_cos, sum_sin)) continue;
        } else if (mag >= o.level_slope) {
          continue;  // a sloping pixel does not join a level region
        } else if (!region_level) {
          continue;  // nor a level pixel a sloping one
        }
        add(j);
      }
    }
    region.mean_z = sum_z / region.pixels;
    region.slope = geometry::Vec2(sum_gx / region.pixels, sum_gy / region.pixels);
    region.normal = geometry::Vec3(-region.slope.x(), -region.slope.y(), 1.0).normalized();
    grown.push_back(std::move(region));
  }
  // Keep the regions large enough and not mere strips (the blends Sobel makes along creases
  // and steps): a third of a region's pixels must be inside it, their four neighbours in it too.
  std::vector<int> core(grown.size() + 1, 0);
  for (int r = 1; r + 1 < rows; ++r) {
    for (int c = 1; c + 1 < cols; ++c) {
      const int i = r * cols + c, l = provisional[i];
      if (l != 0 && provisional[i - 1] == l && provisional[i + 1] == l &&
          provisional[i - cols] == l && provisional[i + cols] == l) {
        ++core[l];
      }
    }
  }
  std::vector<int> renumber(grown.size() + 1, 0);
  for (SurfaceRegion& g : grown) {
    if (g.pixels < o.min_pixels || core[g.label] * 3 < g.pixels || 2 * core[g.label] < o.min_pixels)
      continue;
    g.background = std::abs(g.mean_z - table_z) < o.table_band_m && g.slope.norm() < o.level_slope;
    renumber[g.label] = static_cast<int>(out.regions.size()) + 1;
    g.label = renumber[g.label];
    out.regions.push_back(std::move(g));
  }
  for (size_t i = 0; i < out.labels.size(); ++i) {
    const int l = renumber[provisional[i]];
    out.labels[i] = l;
    if (l == 0) continue;
    const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
    out.regions[l - 1].points.emplace_back(image.origin.x() + c * image.step_x_m,
                                           image.origin.y() + r * image.step_y_m, image.z[i]);
  }
  return out;
}

}  // namespace aex::knowledge_sources::range
