#include "knowledge_sources/range/workspace_scan.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace aex::knowledge_sources::range {

std::vector<FoundObject> FindObjects(const RangeImage& image, double table_z,
                                     const WorkspaceScanOptions& o) {
  std::vector<FoundObject> out;
  if (image.rows < 1 || image.cols < 1 ||
      image.z.size() != static_cast<size_t>(image.rows) * image.cols) {
    return out;
  }
  cv::Mat mask(image.rows, image.cols, CV_8U, cv::Scalar(0));
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const float z = image.at(r, c);
      if (std::isfinite(z) && z - table_z > o.min_height_m) mask.at<uint8_t>(r, c) = 255;
    }
  }
  // Readings with no return beside object readings: an object's steep sides.
  cv::Mat grown = mask.clone();
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      if (std::isfinite(image.at(r, c))) continue;
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if (rr >= 0 && rr < image.rows && cc >= 0 && cc < image.cols &&
              mask.at<uint8_t>(rr, cc)) {
            grown.at<uint8_t>(r, c) = 255;
          }
        }
      }
    }
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(grown, labels, stats, centroids, 8, CV_32S);
  for (int l = 1; l < n; ++l) {
    const int pixels = stats.at<int>(l, cv::CC_STAT_AREA);
    if (pixels < o.min_pixels) continue;
    const int x0 = stats.at<int>(l, cv::CC_STAT_LEFT), y0 = stats.at<int>(l, cv::CC_STAT_TOP);
    const int w = stats.at<int>(l, cv::CC_STAT_WIDTH), h = stats.at<int>(l, cv::CC_STAT_HEIGHT);
    double top = table_z;
    for (int r = y0; r < y0 + h; ++r) {
      for (int c = x0; c < x0 + w; ++c) {
        const float z = image.at(r, c);
        if (labels.at<int>(r, c) == l && std::isfinite(z))
          top = std::max(top, static_cast<double>(z));
      }
    }
    FoundObject f;
    f.pixels = pixels;
    const double cx = centroids.at<double>(l, 0), cy = centroids.at<double>(l, 1);
    // The height at the centroid: the nearest object reading to it.
    double best = 1e18, z_at = top;
    for (int r = y0; r < y0 + h; ++r) {
      for (int c = x0; c < x0 + w; ++c) {
        const float z = image.at(r, c);
        const double d = (c - cx) * (c - cx) + (r - cy) * (r - cy);
        if (labels.at<int>(r, c) == l && std::isfinite(z) && z - table_z > o.min_height_m &&
            d < best) {
          best = d;
          z_at = z;
        }
      }
    }
    f.position = geometry::Vec3(image.origin.x() + cx * image.step_x_m,
                                image.origin.y() + cy * image.step_y_m, z_at);
    f.bbox =
        geometry::Box3(geometry::Vec3(image.origin.x() + (x0 - 0.5) * image.step_x_m,
                                      image.origin.y() + (y0 - 0.5) * image.step_y_m, table_z),
                       geometry::Vec3(image.origin.x() + (x0 + w - 0.5) * image.step_x_m,
                                      image.origin.y() + (y0 + h - 0.5) * image.step_y_m, top));
    out.push_back(f);
  }
  return out;
}

}  // namespace aex::knowledge_sources::range
