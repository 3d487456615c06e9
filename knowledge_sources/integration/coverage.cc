#include "knowledge_sources/integration/coverage.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>

#include "geometry/plane.h"
#include "geometry/polygon.h"

namespace aex::knowledge_sources::integration {

using geometry::Polygon2;
using geometry::Vec2;
using geometry::Vec3;

namespace {

// The width of a part of a grid's cells (indices r * cols + c): twice the largest distance from
// a cell's middle to the edge of the part, in cells (the Euclidean distance to the nearest cell
// outside, less half a cell). A strip one cell wide is 1, a disc of diameter D about D: a part
// is as wide as the thickest place in it, not as its area spread along its longest chord (an
// undercut's corner, which joins a strip along the table, random-convex-1050 o3).
double InscribedWidth(const std::vector<int>& part, int cols, int rows) {
  int c0 = cols, c1 = -1, r0 = rows, r1 = -1;
  for (int i : part) {
    c0 = std::min(c0, i % cols), c1 = std::max(c1, i % cols);
    r0 = std::min(r0, i / cols), r1 = std::max(r1, i / cols);
  }
  if (c1 < c0) return 0;
  // The part's bounds and a cell outside all round.
  cv::Mat inside = cv::Mat::zeros(r1 - r0 + 3, c1 - c0 + 3, CV_8U);
  for (int i : part) inside.at<uint8_t>(i / cols - r0 + 1, i % cols - c0 + 1) = 1;
  cv::Mat distance;
  cv::distanceTransform(inside, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  double deepest = 0;
  cv::minMaxLoc(distance, nullptr, &deepest);
  return 2 * (deepest - 0.5);
}

}  // namespace

std::optional<UnseenPart> LargestUnseenPart(const geometry::Polyhedron& poly, int plane,
                                            std::span<const std::vector<Vec3>> measurements,
                                            const CoverageOptions& options) {
  if (plane < 0 || static_cast<size_t>(plane) >= poly.planes.size() || options.step_m <= 0)
    return std::nullopt;
  const geometry::Plane& p = poly.planes[plane];
  const auto [u, v] = geometry::PlaneBasis(p.normal());
  const auto flat = [&](const Vec3& x) { return Vec2(x.dot(u), x.dot(v)); };

  // The loops on the plane (outer ones and holes: a point is on the face when an odd number
  // of them contains it) and their bounds.
  std::vector<Polygon2> loops;
  double face_m2 = 0;
  Vec2 lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const geometry::PolyFace& f : poly.faces) {
    if (f.plane != plane || f.loop.size() < 3) continue;
    std::vector<Vec2> loop;
    for (int i : f.loop) {
      loop.push_back(flat(poly.vertices[i]));
      lo = lo.cwiseMin(loop.back());
      hi = hi.cwiseMax(loop.back());
    }
    loops.emplace_back(std::move(loop));
    face_m2 += (f.is_hole ? -1 : 1) * loops.back().Area();
  }
  if (loops.empty()) return std::nullopt;
  std::vector<std::vector<Vec2>> hulls;
  for (const std::vector<Vec3>& m : measurements) {
    std::vector<Vec2> q;
    for (const Vec3& x : m) q.push_back(flat(x));
    if (!q.empty()) hulls.push_back(geometry::ConvexHull(std::move(q)));
  }

  // The samples at the middles of the grid's cells: on the face and seen by none.
  const double step = options.step_m;
  const int cols = static_cast<int>(std::ceil((hi.x() - lo.x()) / step));
  const int rows = static_cast<int>(std::ceil((hi.y() - lo.y()) / step));
  if (cols <= 0 || rows <= 0 || static_cast<double>(cols) * rows > 4e6) return std::nullopt;
  const auto at = [&](int c, int r) {
    return Vec2(lo.x() + (c + 0.5) * step, lo.y() + (r + 0.5) * step);
  };
  std::vector<char> unseen(static_cast<size_t>(cols) * rows, 0);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Vec2 q = at(c, r);
      int containing = 0;
      for (const Polygon2& loop : loops) containing += loop.Contains(q);
      if (containing % 2 == 0) continue;
      const bool seen = std::any_of(hulls.begin(), hulls.end(), [&](const std::vector<Vec2>& h) {
        return geometry::NearConvexHull(h, q, options.margin_m);
      });
      unseen[static_cast<size_t>(r) * cols + c] = !seen;
    }
  }

  // The largest part of the unseen samples that join along the grid's rows and columns.
  std::vector<int> best, part, stack;
  std::vector<char> visited(unseen.size(), 0);
  for (size_t start = 0; start < unseen.size(); ++start) {
    if (!unseen[start] || visited[start]) continue;
    part.clear();
    stack.assign(1, static_cast<int>(start));
    visited[start] = 1;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      part.push_back(i);
      const int r = i / cols, c = i % cols;
      for (const auto& [dr, dc] :
           {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const int rr = r + dr, cc = c + dc;
        if (rr < 0 || rr >= rows || cc < 0 || cc >= cols) continue;
        const size_t j = static_cast<size_t>(rr) * cols + cc;
        if (unseen[j] && !visited[j]) {
          visited[j] = 1;
          stack.push_back(static_cast<int>(j));
        }
      }
    }
    if (part.size() > best.size()) best = part;
  }
  const double area = static_cast<double>(best.size()) * step * step;
  if (best.empty() || area < options.least_area_m2) return std::nullopt;
  std::vector<Vec2> samples;
  Vec2 mean = Vec2::Zero();
  for (int i : best) {
    samples.push_back(at(i % cols, i / cols));
    mean += samples.back() / static_cast<double>(best.size());
  }
  // The hull of the samples' cells, not of their middles.
  std::vector<Vec2> cells;
  for (const Vec2& s : samples) {
    for (const auto& [du, dv] :
         {std::pair{-0.5, -0.5}, std::pair{0.5, -0.5}, std::pair{0.5, 0.5}, std::pair{-0.5, 0.5}})
      cells.push_back(s + step * Vec2(du, dv));
  }
  const std::vector<Vec2> hull = geometry::ConvexHull(std::move(cells));
  if (InscribedWidth(best, cols, rows) * step < options.least_width_m) return std::nullopt;
  UnseenPart out;
  const auto lift = [&](const Vec2& q) { return q.x() * u + q.y() * v + p.offset() * p.normal(); };
  for (const Vec2& q : hull) out.corners.push_back(lift(q));
  out.centre = lift(mean);
  out.area_m2 = area;
  out.face_m2 = face_m2;
  return out;
}

}  // namespace aex::knowledge_sources::integration
