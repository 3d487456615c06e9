#include "knowledge_sources/vision/localize.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "geometry/ray.h"

namespace aex::knowledge_sources::vision {

namespace {

using geometry::Vec3;

// Where the line of sight through pixel (u, v) meets the plane z = table_z.
std::optional<Vec3> OnTable(const drivers::CameraFrame& f, double u, double v, double table_z) {
  const Vec3 dir_cam((u - f.intrinsics.cx) / f.intrinsics.fx,
                     (v - f.intrinsics.cy) / f.intrinsics.fy, 1.0);
  const geometry::Ray ray(f.base_T_camera.translation(), f.base_T_camera.Rotate(dir_cam));
  auto t = ray.Intersect(*geometry::Plane::Create(Vec3::UnitZ(), table_z));
  if (!t) return std::nullopt;
  return ray.At(*t);
}

// Whether the eight pixels of a row from x on are all zero (most of a mask's are): a loop over
// the row skips them at once.
bool SkipEightZeros(const uint8_t* row, int x, int width) {
  if (x + 8 > width) return false;
  uint64_t eight;
  std::memcpy(&eight, row + x, 8);
  return eight == 0;
}

// The pixels the table's area is seen in: the box of its corners' pixels and two pixels more,
// within the image; the whole image when there is no area or a corner is behind the camera.
cv::Rect TableView(const drivers::CameraFrame& f, double table_z, const geometry::Box2& area) {
  const cv::Rect image(0, 0, f.image.width, f.image.height);
  if (area.empty()) return image;
  const geometry::Pose camera_T_base = f.base_T_camera.Inverse();
  double u0 = HUGE_VAL, v0 = HUGE_VAL, u1 = -HUGE_VAL, v1 = -HUGE_VAL;
  for (const double x : {area.min().x(), area.max().x()}) {
    for (const double y : {area.min().y(), area.max().y()}) {
      const Vec3 p = camera_T_base * Vec3(x, y, table_z);
      if (!(p.z() > 1e-6)) return image;
      const double u = f.intrinsics.fx * p.x() / p.z() + f.intrinsics.cx;
      const double v = f.intrinsics.fy * p.y() / p.z() + f.intrinsics.cy;
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
  }
  const double limit = 1e6;  // a corner seen nearly edge-on: no tighter than the image
  if (!(u1 - u0 < limit && v1 - v0 < limit)) return image;
  const int x0 = static_cast<int>(std::floor(u0)) - 2, y0 = static_cast<int>(std::floor(v0)) - 2;
  const int x1 = static_cast<int>(std::floor(u1)) + 3, y1 = static_cast<int>(std::floor(v1)) + 3;
  cv::Rect view = cv::Rect(x0, y0, x1 - x0, y1 - y0) & image;
  // Even sides: OpenCV labels an image of an odd width or height half as fast.
  const auto even = [](int& start, int& size, int end) {
    if (size % 2 == 0) return;
    if (start + size < end) {
      ++size;
    } else if (start > 0) {
      --start, ++size;
    }
  };
  even(view.x, view.width, image.width);
  even(view.y, view.height, image.height);
  return view;
}

}  // namespace

Result<Localization> LocalizeObjects(const drivers::CameraFrame& frame, double table_z,
                                     const LocalizeOptions& options) {
  const auto& img = frame.image;
  if (img.width <= 0 || img.height <= 0 ||
      img.pixels.size() != static_cast<size_t>(img.width) * img.height) {
    return InvalidArgument("the camera image is empty or malformed");
  }
  Localization out;
  const Histogram histogram = HistogramOf(img.pixels);
  out.histogram = DynamicThresholds(histogram, options.thresholds);
  const auto& thresholds = out.histogram.thresholds;
  if (thresholds.empty()) {
    return FailedPrecondition(
        "the image has a single grey-level mode (too dark, saturated, or "
        "nothing on the table): no threshold separates objects");
  }
  const auto class_of = [&](int grey) {
    return static_cast<int>(std::upper_bound(thresholds.begin(), thresholds.end(), grey - 1) -
                            thresholds.begin());
  };
  // The table: the class with the most pixels. (Not the class of the highest histogram peak:
  // with noisy grey levels the table's peak spreads out and flattens, while the black around
  // the table piles up at grey level 0 where the noise is clipped, and outgrows it.)
  std::vector<double> mass(thresholds.size() + 1, 0);
  for (int grey = 0; grey < static_cast<int>(histogram.size()); ++grey)
    mass[class_of(grey)] += histogram[grey];
  out.table_class = static_cast<int>(std::max_element(mass.begin(), mass.end()) - mass.begin());
  const cv::Mat whole(img.height, img.width, CV_8UC1, const_cast<uint8_t*>(img.pixels.data()));
  // Only the part of the image the table's area is seen in (the box of its corners' pixels and
  // two pixels more) is looked at: nothing outside it can be an object. A dark patch that
  // reaches this part's edge reaches beyond the table's area, as the dark around the table
  // does.
  const cv::Rect roi = TableView(frame, table_z, options.table_area);
  out.thresholded.width = img.width;
  out.thresholded.height = img.height;
  out.thresholded.pixels.assign(img.pixels.size(), 0);
  if (roi.empty()) return out;
  const cv::Mat image = whole(roi);
  const int width = roi.width, height = roi.height;
  // The working images, kept from one call to the next on each thread: a frame's worth of fresh
  // memory is paged in anew on every call otherwise, which costs more than the labelling.
  thread_local struct {
    cv::Mat bright, dark, mask, near_bright, filled, labels, stats, centroids, opened;
  } scratch;
  cv::Mat& bright = scratch.bright;
  cv::Mat& dark = scratch.dark;
  // Pixels of a class above the table's (brighter) and below it (darker): class c holds the
  // grey levels above threshold c - 1 up to threshold c.
  const int table = out.table_class;
  if (table < static_cast<int>(thresholds.size())) {
    cv::threshold(image, bright, thresholds[table], 255, cv::THRESH_BINARY);
  } else {
    bright.create(height, width, CV_8UC1);
    bright.setTo(0);
  }
  if (table > 0) {
    cv::threshold(image, dark, thresholds[table - 1], 255, cv::THRESH_BINARY_INV);
  } else {
    dark.create(height, width, CV_8UC1);
    dark.setTo(0);
  }
  // Only what lies on the table (the camera's ray through the pixel, on its plane). The ray's
  // direction is linear in the pixel's column: a row at a time, an addition a pixel.
  const auto on_table_only = [&](cv::Mat& m) {
    if (options.table_area.empty()) return;
    const Eigen::Matrix3d r = frame.base_T_camera.rotation().toRotationMatrix();
    const Vec3 origin = frame.base_T_camera.translation();
    const auto& k = frame.intrinsics;
    const Vec3 step = r.col(0) / k.fx;
    for (int y = 0; y < height; ++y) {
      uint8_t* row = m.ptr<uint8_t>(y);
      const Vec3 start =
          r * Vec3((roi.x + 0.5 - k.cx) / k.fx, (roi.y + y + 0.5 - k.cy) / k.fy, 1.0);
      for (int x = 0; x < width; ++x) {
        if (SkipEightZeros(row, x, width)) {
          x += 7;
          continue;
        }
        if (!row[x]) continue;
        // OnTable's point, without normalizing the ray's direction.
        const Vec3 dir = start + x * step;
        const double t = (table_z - origin.z()) / dir.z();
        const bool ahead = std::isfinite(t) && t >= 0;
        if (!ahead || !options.table_area.Contains(
                          geometry::Vec2(origin.x() + t * dir.x(), origin.y() + t * dir.y()))) {
          row[x] = 0;
        }
      }
    }
  };
  on_table_only(bright);
  // The dark patches, each kept as an object unless
  // - it reaches the image's border: the dark around the table (not even the strip of it that
  //   a camera a little off its calibration sees inside the table's area is an object);
  // - it touches a brighter object: its shadow on the table, or a face of it in shade (left
  //   out, or a shadow would join the object to a neighbour it falls on; the range sensor's
  //   scans give the object's box its sides).
  // A dark patch on its own is a dark object.
  cv::Mat& mask = scratch.mask;
  {
    // Each such patch is filled away from a seed in it (a border pixel, a pixel next to a
    // brighter one): a flood fill a patch, where labelling them all would visit every pixel.
    cv::Mat& near_bright = scratch.near_bright;
    cv::dilate(bright, near_bright, cv::Mat::ones(3, 3, CV_8UC1));
    // With a mask of its own, cv::floodFill makes (and pages in) a fresh one for every fill.
    cv::Mat& filled = scratch.filled;
    filled.create(height + 2, width + 2, CV_8UC1);
    filled.setTo(0);
    const auto drop = [&](int x, int y) {
      if (dark.at<uint8_t>(y, x))
        cv::floodFill(dark, filled, cv::Point(x, y), cv::Scalar(0), nullptr, cv::Scalar(0),
                      cv::Scalar(0), 8 | (1 << 8));
    };
    for (int x = 0; x < width; ++x) drop(x, 0), drop(x, height - 1);
    for (int y = 0; y < height; ++y) drop(0, y), drop(width - 1, y);
    // The seeds in one pass, eight pixels at a time where no dark one is among them (most of
    // the image, once the dark around the table is gone).
    for (int y = 0; y < height; ++y) {
      const uint8_t* d = dark.ptr<uint8_t>(y);
      const uint8_t* b = near_bright.ptr<uint8_t>(y);
      for (int x = 0; x < width; ++x) {
        if (SkipEightZeros(d, x, width)) {
          x += 7;
          continue;
        }
        if (d[x] && b[x]) drop(x, y);
      }
    }
    on_table_only(dark);
    cv::bitwise_or(bright, dark, mask);
  }
  cv::Mat& labels = scratch.labels;
  cv::Mat& stats = scratch.stats;
  cv::Mat& centroids = scratch.centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  // What is no more than a pixel or two wide is no object: the blurred rim of the table's edge,
  // which reads darker than the table, a line of noisy pixels. A region counts by what of it an
  // opening (3 x 3) leaves; an object of 15 mm (20 pixels) or a key's shaft (7) keeps nearly
  // all, and keeps its own pixels.
  // Opened and counted within each region's box and two pixels more (all that an opening's
  // value at the region's pixels depends on): the background, most of the image, is not visited.
  // Region k's box, in the view's pixels.
  const auto box_of = [&](int k) {
    return cv::Rect(stats.at<int>(k, cv::CC_STAT_LEFT), stats.at<int>(k, cv::CC_STAT_TOP),
                    stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT));
  };
  std::vector<int> solid(n, 0);
  {
    cv::Mat& opened = scratch.opened;
    const cv::Mat kernel = cv::Mat::ones(3, 3, CV_8UC1);
    for (int k = 1; k < n; ++k) {
      if (stats.at<int>(k, cv::CC_STAT_AREA) < options.min_region_px) continue;
      const cv::Rect r = box_of(k);
      const cv::Rect box = (r + cv::Size(4, 4) - cv::Point(2, 2)) & cv::Rect(0, 0, width, height);
      cv::morphologyEx(mask(box), opened, cv::MORPH_OPEN, kernel, cv::Point(-1, -1), 1,
                       cv::BORDER_CONSTANT, cv::Scalar(0));
      for (int y = r.y; y < r.br().y; ++y) {
        const int* l = labels.ptr<int>(y);
        const uint8_t* o = opened.ptr<uint8_t>(y - box.y) - box.x;
        for (int x = r.x; x < r.br().x; ++x) solid[k] += l[x] == k && o[x];
      }
    }
  }
  std::vector<int> keep(n, 0);
  for (int k = 1; k < n; ++k) {
    const cv::Rect b = box_of(k);
    const int x = b.x, y = b.y, w = b.width, h = b.height;
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    const bool border = x == 0 || y == 0 || x + w == width || y + h == height;
    if (area < options.min_region_px || solid[k] < options.min_region_px || border) continue;
    Region r;
    r.pixels = area;
    r.centroid_px = geometry::Vec2(roi.x + centroids.at<double>(k, 0) + 0.5,
                                   roi.y + centroids.at<double>(k, 1) + 0.5);
    auto c = OnTable(frame, r.centroid_px.x(), r.centroid_px.y(), table_z);
    if (!c) continue;
    r.position = *c;
    const int u0 = roi.x + x, v0 = roi.y + y;
    for (auto [u, v] : {std::pair{u0, v0}, std::pair{u0 + w, v0}, std::pair{u0, v0 + h},
                        std::pair{u0 + w, v0 + h}}) {
      if (auto q = OnTable(frame, u, v, table_z)) r.bbox.Extend(*q);
    }
    keep[k] = 1;
    out.regions.push_back(r);
  }
  // The thresholded image: each region kept, within its own box.
  for (int k = 1; k < n; ++k) {
    if (!keep[k]) continue;
    const cv::Rect r = box_of(k);
    for (int y = r.y; y < r.br().y; ++y) {
      const int* l = labels.ptr<int>(y);
      uint8_t* t =
          out.thresholded.pixels.data() + static_cast<size_t>(roi.y + y) * img.width + roi.x;
      for (int x = r.x; x < r.br().x; ++x) {
        if (l[x] == k) t[x] = 255;
      }
    }
  }
  std::sort(out.regions.begin(), out.regions.end(),
            [](const Region& a, const Region& b) { return a.pixels > b.pixels; });
  return out;
}

int MatchRegion(const std::vector<Region>& regions, const geometry::Vec3& was,
                const geometry::Box3& was_box, const std::vector<geometry::Vec3>& others,
                double within_m) {
  int best = -1;
  double best_d = within_m;
  for (size_t i = 0; i < regions.size(); ++i) {
    const Region& r = regions[i];
    const double d = (r.position - was).head<2>().norm();
    if (d > best_d) continue;
    bool alike = true;
    for (int k = 0; k < 2; ++k) {
      const double a = r.bbox.Size()[k], b = was_box.Size()[k];
      alike = alike && std::abs(a - b) <= 0.3 * std::max(a, b);
    }
    bool nearer_other = false;
    for (const geometry::Vec3& o : others)
      nearer_other = nearer_other || (r.position - o).head<2>().norm() < d;
    if (alike && !nearer_other) best = static_cast<int>(i), best_d = d;
  }
  return best;
}

}  // namespace aex::knowledge_sources::vision
