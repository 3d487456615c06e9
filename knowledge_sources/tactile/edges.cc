#include "knowledge_sources/tactile/edges.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "geometry/angles.h"
#include "geometry/polygon.h"
#include "knowledge_sources/tactile/composite.h"

namespace aex::knowledge_sources::tactile {

using geometry::Vec2;
using geometry::Vec3;

FaceFrame FaceFrame::Of(const geometry::Plane& plane, const Vec3& near) {
  FaceFrame f;
  f.n = plane.normal();
  f.origin = plane.Project(near);
  const Vec3 x = std::abs(f.n.x()) < 0.9 ? Vec3(Vec3::UnitX()) : Vec3(Vec3::UnitY());
  f.u = (x - x.dot(f.n) * f.n).normalized();
  f.v = f.n.cross(f.u);
  return f;
}

BoundaryPoints BoundaryOf(const drivers::TactileImprint& t, const FaceFrame& face) {
  const auto on = [&](int r, int c) { return t.pressure[r * t.cols + c] > kContact; };
  const auto at = [&](double r, double c) {
    return face.ToFace(t.base_T_pad * Vec3((c - (t.cols - 1) / 2.0) * t.pitch_m,
                                           (r - (t.rows - 1) / 2.0) * t.pitch_m, 0));
  };
  BoundaryPoints out;
  for (int r = 0; r < t.rows; ++r) {
    for (int c = 0; c < t.cols; ++c) {
      if (!on(r, c)) continue;
      for (auto [dr, dc] : {std::pair{0, 1}, std::pair{0, -1}, std::pair{1, 0}, std::pair{-1, 0}}) {
        const int rr = r + dr, cc = c + dc;
        // Only a clear step counts: next to a taxel that reads nothing, not one that reads a
        // little (the far side of a slightly tilted pad).
        if (rr <= 0 || cc <= 0 || rr >= t.rows - 1 || cc >= t.cols - 1 ||
            t.pressure[rr * t.cols + cc] >= 0.25f)
          continue;
        out.points.push_back(at(r + 0.5 * dr, c + 0.5 * dc));  // between the two taxels
        out.outward.push_back(at(rr, cc) - at(r, c));
      }
    }
  }
  return out;
}

std::optional<EdgeLine> EdgeInImprint(const drivers::TactileImprint& t, const FaceFrame& face) {
  return StrongestEdge(BoundaryOf(t, face), t.pitch_m);
}

std::optional<EdgeLine> StrongestEdge(const BoundaryPoints& boundary, double pitch_m) {
  std::vector<Vec2> points = boundary.points;
  if (points.size() < 4) return std::nullopt;
  // Coarse: the Hough transform's strongest line (2 deg, half-taxel bins), so that a corner
  // under the pad gives its longer edge, not a line between the two.
  const double bin = 0.5 * pitch_m;
  int best_count = 0;
  double best_theta = 0, best_rho = 0;
  for (int k = 0; k < 90; ++k) {
    const double theta = k * M_PI / 90;
    const Vec2 dir(std::cos(theta), std::sin(theta));
    std::map<long, int> votes;
    for (const Vec2& p : points) ++votes[std::lround(p.dot(dir) / bin)];
    for (const auto& [rho, count] : votes) {
      if (count > best_count) best_count = count, best_theta = theta, best_rho = rho * bin;
    }
  }
  // Fine: the minimum squared error line through the points near it, twice (the second time
  // through the points near the first fit).
  Vec2 normal(std::cos(best_theta), std::sin(best_theta)), along(-normal.y(), normal.x()),
      mean = Vec2::Zero();
  double offset = best_rho;
  const std::vector<Vec2>& all = boundary.points;
  const std::vector<Vec2>& all_outward = boundary.outward;
  Vec2 out = Vec2::Zero();  // the inliers' steps out of contact, summed
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<Vec2> near;
    out = Vec2::Zero();
    for (size_t i = 0; i < all.size(); ++i) {
      if (std::abs(all[i].dot(normal) - offset) < (pass == 0 ? 1.0 : 0.75) * 2 * bin) {
        near.push_back(all[i]);
        out += all_outward[i];
      }
    }
    if (near.size() < 4) return std::nullopt;
    points = near;
    const geometry::FittedLine line = geometry::FitLine(points);
    mean = line.point;
    along = line.direction;
    normal = Vec2(-along.y(), along.x());
    offset = normal.dot(mean);
  }
  double lo = 1e9, hi = -1e9, sq = 0;
  for (const Vec2& p : points) {
    const double a = (p - mean).dot(along), d = (p - mean).dot(normal);
    lo = std::min(lo, a), hi = std::max(hi, a), sq += d * d;
  }
  EdgeLine e;
  e.points = static_cast<int>(points.size());
  e.rms_m = std::sqrt(sq / points.size());
  if (hi - lo < 3 * pitch_m || e.rms_m > 0.6 * pitch_m) return std::nullopt;
  // Out of the face: the way its points step out of contact.
  if (normal.dot(out) < 0) normal = -normal;
  e.normal = normal;
  e.offset = normal.dot(mean);
  return e;
}

FacePolygon PolygonOf(const std::vector<EdgeLine>& lines) {
  // One edge per side of the face: lines within 25 deg of each other are the same side, seen
  // from several directions. The straightest of them (the least rms: a corner under the pad
  // fits worse) decides, and those that agree with it (8 deg, 3 mm) are averaged, weighted by
  // their points.
  std::vector<bool> used(lines.size(), false);
  std::vector<EdgeLine> merged;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (used[i]) continue;
    std::vector<size_t> side;
    for (size_t j = 0; j < lines.size(); ++j) {
      if (!used[j] && lines[j].normal.dot(lines[i].normal) > std::cos(geometry::Radians(25)))
        side.push_back(j);
    }
    size_t best = side.front();
    for (size_t j : side) {
      if (lines[j].rms_m < lines[best].rms_m) best = j;
    }
    EdgeLine e = lines[best];
    Vec2 normal = Vec2::Zero();
    double offset = 0, weight = 0;
    e.points = 0;
    for (size_t j : side) {
      used[j] = true;
      const EdgeLine& l = lines[j];
      if (l.normal.dot(lines[best].normal) < std::cos(geometry::Radians(8)) ||
          std::abs(l.offset - lines[best].offset) > 0.003)
        continue;
      normal += l.points * l.normal;
      offset += l.points * l.offset;
      weight += l.points;
      e.points += l.points;
    }
    e.normal = normal.normalized();
    e.offset = offset / weight;
    merged.push_back(e);
  }
  std::sort(merged.begin(), merged.end(), [](const EdgeLine& a, const EdgeLine& b) {
    return std::atan2(a.normal.y(), a.normal.x()) < std::atan2(b.normal.y(), b.normal.x());
  });
  FacePolygon out;
  out.edges = merged;
  for (size_t i = 0; i < merged.size(); ++i) {
    const EdgeLine& a = merged[i];
    const EdgeLine& b = merged[(i + 1) % merged.size()];
    const std::optional<Vec2> v = merged.size() < 2 ? std::nullopt : Meet(a, b);
    out.vertices.push_back(v);
  }
  return out;
}

std::optional<Vec2> Meet(const EdgeLine& a, const EdgeLine& b) {
  const double det = a.normal.x() * b.normal.y() - a.normal.y() * b.normal.x();
  if (std::abs(det) < std::sin(geometry::Radians(20))) return std::nullopt;
  return Vec2((a.offset * b.normal.y() - b.offset * a.normal.y()) / det,
              (a.normal.x() * b.offset - b.normal.x() * a.offset) / det);
}

}  // namespace aex::knowledge_sources::tactile
