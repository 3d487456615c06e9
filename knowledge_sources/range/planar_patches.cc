#include "knowledge_sources/range/planar_patches.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <deque>

#include "knowledge_sources/range/surface_count.h"

namespace aex::knowledge_sources::range {

namespace {

using geometry::Vec3;

// Sums of points, enough for a least-squares plane at any time.
struct Moments {
  double n = 0;
  Vec3 sum = Vec3::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  void Add(const Vec3& p) {
    n += 1;
    sum += p;
    outer += p * p.transpose();
  }
  // The plane (normal toward `up`) and the residual variance along its normal.
  bool Fit(const Vec3& up, geometry::Plane* plane, double* variance) const {
    if (n < 3) return false;
    const Vec3 mean = sum / n;
    const Eigen::Matrix3d scatter = outer / n - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    Vec3 normal = eig.eigenvectors().col(0);
    if (normal.dot(up) < 0) normal = -normal;
    // Collinear points fit any plane through their line.
    if (eig.eigenvalues()(1) < 1e-10) return false;
    Result<geometry::Plane> p = geometry::Plane::FromPointNormal(mean, normal);
    if (!p.ok()) return false;
    *plane = *p;
    *variance = std::max(0.0, eig.eigenvalues()(0));
    return true;
  }
};

}  // namespace

PatchSegmentation SegmentPlanarPatches(const RangeImage& image, double table_z,
                                       const PatchOptions& options) {
  const size_t count =
      static_cast<size_t>(std::max(0, image.rows)) * static_cast<size_t>(std::max(0, image.cols));
  PointGrid grid;
  if (image.rows > 0 && image.cols > 0 && image.z.size() == count) {
    grid.rows = image.rows;
    grid.cols = image.cols;
    for (int r = 0; r < image.rows; ++r) {
      for (int c = 0; c < image.cols; ++c) {
        const float z = image.at(r, c);
        grid.valid.push_back(std::isfinite(z));
        grid.points.emplace_back(image.origin.x() + c * image.step_x_m,
                                 image.origin.y() + r * image.step_y_m, std::isfinite(z) ? z : 0);
      }
    }
  }
  PatchSegmentation all = SegmentPointGrid(grid, options);
  // The table is no patch.
  PatchSegmentation out;
  out.labels.assign(all.labels.size(), 0);
  std::vector<int> renumbered(all.patches.size() + 1, 0);
  for (size_t i = 0; i < all.patches.size(); ++i) {
    if (IsTablePatch(all.patches[i], table_z, options.table_band_m, 0.999)) continue;
    out.patches.push_back(std::move(all.patches[i]));
    renumbered[i + 1] = static_cast<int>(out.patches.size());
  }
  for (size_t i = 0; i < all.labels.size(); ++i) out.labels[i] = renumbered[all.labels[i]];
  return out;
}

bool IsTablePatch(const PlanarPatch& patch, double table_z, double band_m, double least_normal_z) {
  const geometry::Vec3 n = patch.plane.normal();
  if (n.z() < least_normal_z || patch.points.empty()) return false;
  geometry::Vec3 middle = geometry::Vec3::Zero();
  for (const geometry::Vec3& x : patch.points)
    middle += x / static_cast<double>(patch.points.size());
  const double height = (patch.plane.offset() - n.x() * middle.x() - n.y() * middle.y()) / n.z();
  return std::abs(height - table_z) < band_m;
}

PatchSegmentation SegmentPointGrid(const PointGrid& grid, const PatchOptions& options) {
  const int rows = grid.rows, cols = grid.cols;
  const size_t count =
      static_cast<size_t>(std::max(0, rows)) * static_cast<size_t>(std::max(0, cols));
  PatchSegmentation out;
  out.labels.assign(count, 0);
  if (rows <= 0 || cols <= 0 || grid.points.size() != count || grid.valid.size() != count)
    return out;
  const Vec3 up = grid.toward_sensor.normalized();
  const auto index = [cols](int r, int c) { return static_cast<size_t>(r) * cols + c; };
  const auto valid = [&](int r, int c) {
    return r >= 0 && c >= 0 && r < rows && c < cols && grid.valid[index(r, c)];
  };
  const auto point = [&](int r, int c) -> const Vec3& { return grid.points[index(r, c)]; };
  const double band = std::max(options.sigmas * options.noise_m, options.floor_m);

  // 1. Seeds: readings whose neighbourhood is one plane within the noise.
  struct Seed {
    double rms;
    int r, c;
  };
  std::vector<Seed> seeds;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (!valid(r, c)) continue;
      Moments m;
      for (int dr = -2; dr <= 2; ++dr) {
        for (int dc = -2; dc <= 2; ++dc) {
          if (valid(r + dr, c + dc)) m.Add(point(r + dr, c + dc));
        }
      }
      geometry::Plane plane;
      double variance = 0;
      if (m.n < 20 || !m.Fit(up, &plane, &variance)) continue;
      const double rms = std::sqrt(variance);
      if (rms <= band / 2) seeds.push_back({rms, r, c});
    }
  }
  std::sort(seeds.begin(), seeds.end(), [](const Seed& a, const Seed& b) {
    return a.rms != b.rms ? a.rms < b.rms : a.r * 100000 + a.c < b.r * 100000 + b.c;
  });

  // 2. Regions grown from the smoothest seeds.
  std::vector<int> region(count, 0);
  int next = 0;
  std::vector<std::vector<std::pair<int, int>>> members;
  for (const Seed& s : seeds) {
    if (region[index(s.r, s.c)] != 0) continue;
    const int label = ++next;
    Moments m;
    for (int dr = -2; dr <= 2; ++dr) {
      for (int dc = -2; dc <= 2; ++dc) {
        if (valid(s.r + dr, s.c + dc) && region[index(s.r + dr, s.c + dc)] == 0)
          m.Add(point(s.r + dr, s.c + dc));
      }
    }
    geometry::Plane plane;
    double variance = 0;
    if (!m.Fit(up, &plane, &variance)) continue;
    Moments grown;
    std::vector<std::pair<int, int>> taken;
    std::deque<std::pair<int, int>> frontier{{s.r, s.c}};
    region[index(s.r, s.c)] = label;
    double refit_at = 25;
    while (!frontier.empty()) {
      const auto [r, c] = frontier.front();
      frontier.pop_front();
      taken.emplace_back(r, c);
      grown.Add(point(r, c));
      if (grown.n >= refit_at) {
        (void)grown.Fit(up, &plane, &variance);
        refit_at *= 1.5;
      }
      for (const auto& [dr, dc] :
           {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const int rr = r + dr, cc = c + dc;
        if (!valid(rr, cc) || region[index(rr, cc)] != 0) continue;
        if (std::abs(plane.SignedDistance(point(rr, cc))) > band) continue;
        region[index(rr, cc)] = label;
        frontier.emplace_back(rr, cc);
      }
    }
    members.push_back(std::move(taken));
  }

  // 3. A last least-squares fit on each region's inliers; small regions dropped.
  for (const auto& taken : members) {
    if (static_cast<int>(taken.size()) < options.min_points) continue;
    std::vector<Vec3> points;
    for (const auto& [r, c] : taken) points.push_back(point(r, c));
    Result<PlaneFit> fit = FitPlane(points);
    if (!fit.ok()) continue;
    std::vector<Vec3> inliers;
    std::vector<std::pair<int, int>> kept;
    for (size_t i = 0; i < points.size(); ++i) {
      if (std::abs(fit->plane.SignedDistance(points[i])) <= band) {
        inliers.push_back(points[i]);
        kept.push_back(taken[i]);
      }
    }
    if (static_cast<int>(inliers.size()) < options.min_points) continue;
    fit = FitPlane(inliers);
    if (!fit.ok() || fit->spread_m < 1e-4) continue;
    PlanarPatch patch;
    patch.plane = fit->plane.normal().dot(up) >= 0 ? fit->plane : fit->plane.Flipped();
    patch.points = std::move(inliers);
    patch.rms_m = fit->rms_m;
    out.patches.push_back(std::move(patch));
    for (const auto& [r, c] : kept) out.labels[index(r, c)] = static_cast<int>(out.patches.size());
  }
  return out;
}

}  // namespace aex::knowledge_sources::range
