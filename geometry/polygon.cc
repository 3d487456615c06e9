#include "geometry/polygon.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace aex::geometry {

namespace {

double Cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

bool OnSegment(const Vec2& p, const Vec2& q, const Vec2& r) {
  return std::min(p.x(), r.x()) <= q.x() && q.x() <= std::max(p.x(), r.x()) &&
         std::min(p.y(), r.y()) <= q.y() && q.y() <= std::max(p.y(), r.y());
}

int Sign(double v, double eps) { return v > eps ? 1 : (v < -eps ? -1 : 0); }

// Closed segments p1-p2 and p3-p4 share at least one point.
bool SegmentsTouch(const Vec2& p1, const Vec2& p2, const Vec2& p3, const Vec2& p4, double eps) {
  const int d1 = Sign(Cross(p3, p4, p1), eps);
  const int d2 = Sign(Cross(p3, p4, p2), eps);
  const int d3 = Sign(Cross(p1, p2, p3), eps);
  const int d4 = Sign(Cross(p1, p2, p4), eps);
  if (d1 * d2 < 0 && d3 * d4 < 0) return true;
  if (d1 == 0 && OnSegment(p3, p1, p4)) return true;
  if (d2 == 0 && OnSegment(p3, p2, p4)) return true;
  if (d3 == 0 && OnSegment(p1, p3, p2)) return true;
  if (d4 == 0 && OnSegment(p1, p4, p2)) return true;
  return false;
}

}  // namespace

double Polygon2::SignedArea() const {
  double twice = 0.0;
  const size_t n = vertices_.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec2& a = vertices_[i];
    const Vec2& b = vertices_[(i + 1) % n];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice;
}

double Polygon2::Area() const { return std::abs(SignedArea()); }

Vec2 Polygon2::Centroid() const {
  const size_t n = vertices_.size();
  if (n == 0) return Vec2::Zero();
  const double area = SignedArea();
  Vec2 mean = Vec2::Zero();
  for (const Vec2& v : vertices_) mean += v;
  mean /= static_cast<double>(n);
  if (std::abs(area) < 1e-18) return mean;
  Vec2 c = Vec2::Zero();
  for (size_t i = 0; i < n; ++i) {
    // Relative to the mean, for precision far from the origin.
    const Vec2 a = vertices_[i] - mean;
    const Vec2 b = vertices_[(i + 1) % n] - mean;
    const double w = a.x() * b.y() - b.x() * a.y();
    c += (a + b) * w;
  }
  return mean + c / (6.0 * area);
}

double Polygon2::Perimeter() const {
  double total = 0.0;
  const size_t n = vertices_.size();
  for (size_t i = 0; i < n; ++i) total += (vertices_[(i + 1) % n] - vertices_[i]).norm();
  return total;
}

Box2 Polygon2::Bounds() const {
  Box2 box;
  for (const Vec2& v : vertices_) box.Extend(v);
  return box;
}

bool Polygon2::IsSimple() const {
  const size_t n = vertices_.size();
  if (n < 3) return false;
  const Box2 bounds = Bounds();
  const double scale = std::max(bounds.Size().maxCoeff(), 1e-300);
  const double eps = 1e-12 * scale * scale;
  if (std::abs(SignedArea()) <= eps) return false;
  for (size_t i = 0; i < n; ++i) {
    if ((vertices_[(i + 1) % n] - vertices_[i]).norm() <= 1e-12 * scale) return false;
  }
  for (size_t i = 0; i < n; ++i) {
    const Vec2& a1 = vertices_[i];
    const Vec2& a2 = vertices_[(i + 1) % n];
    for (size_t j = i + 1; j < n; ++j) {
      const Vec2& b1 = vertices_[j];
      const Vec2& b2 = vertices_[(j + 1) % n];
      const bool adjacent = (j == i + 1) || (i == 0 && j == n - 1);
      if (adjacent) {
        // Adjacent edges share one vertex; they must not fold back over each other.
        const Vec2& shared = (j == i + 1) ? a2 : a1;
        const Vec2& p = (j == i + 1) ? a1 : a2;
        const Vec2& q = (j == i + 1) ? b2 : b1;
        if (Sign(Cross(shared, p, q), eps) == 0 && (p - shared).dot(q - shared) > 0.0) {
          return false;
        }
        continue;
      }
      if (SegmentsTouch(a1, a2, b1, b2, eps)) return false;
    }
  }
  return true;
}

bool Polygon2::Contains(const Vec2& p) const {
  bool inside = false;
  const size_t n = vertices_.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = vertices_[i];
    const Vec2& b = vertices_[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x();
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

bool Polygon2::IsConvex() const {
  const size_t n = vertices_.size();
  if (n < 3) return false;
  int sign = 0;
  for (size_t i = 0; i < n; ++i) {
    const int s = Sign(Cross(vertices_[i], vertices_[(i + 1) % n], vertices_[(i + 2) % n]), 0.0);
    if (s == 0) continue;
    if (sign == 0) sign = s;
    if (s != sign) return false;
  }
  return sign != 0;
}

std::vector<std::array<int, 3>> Polygon2::Triangulate() const {
  std::vector<std::array<int, 3>> out;
  if (!IsSimple() || !IsCounterClockwise()) return out;
  std::vector<int> poly(vertices_.size());
  for (size_t i = 0; i < poly.size(); ++i) poly[i] = static_cast<int>(i);
  while (poly.size() > 3) {
    const size_t n = poly.size();
    bool clipped = false;
    for (size_t i = 0; i < n && !clipped; ++i) {
      const int a = poly[(i + n - 1) % n], b = poly[i], c = poly[(i + 1) % n];
      const Vec2 &pa = vertices_[a], &pb = vertices_[b], &pc = vertices_[c];
      if (Cross(pa, pb, pc) <= 0) continue;
      bool empty = true;
      for (int q : poly) {
        if (q == a || q == b || q == c) continue;
        const Vec2& p = vertices_[q];
        if (Cross(pa, pb, p) >= 0 && Cross(pb, pc, p) >= 0 && Cross(pc, pa, p) >= 0) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      out.push_back({a, b, c});
      poly.erase(poly.begin() + static_cast<long>(i));
      clipped = true;
    }
    if (!clipped) return {};  // numerically degenerate
  }
  out.push_back({poly[0], poly[1], poly[2]});
  return out;
}

Polygon2 Polygon2::Reversed() const {
  std::vector<Vec2> v(vertices_.rbegin(), vertices_.rend());
  return Polygon2(std::move(v));
}

double SegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-18), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

bool NearConvexHull(const std::vector<Vec2>& hull, const Vec2& p, double margin) {
  if (hull.size() >= 3 && Polygon2(hull).Contains(p)) return true;
  for (size_t k = 0; k < hull.size(); ++k) {
    if (SegmentDistance(p, hull[k], hull[(k + 1) % hull.size()]) <= margin) return true;
  }
  return false;
}

std::vector<Vec2> ConvexHull(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  // Andrew's monotone chain: the lower hull left to right, then the upper one back.
  std::vector<Vec2> hull(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, lower = k + 1; i > 0; --i) {
    while (k >= lower && Cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

FittedLine FitLine(const std::vector<Vec2>& points) {
  FittedLine line;
  if (points.empty()) return line;
  for (const Vec2& p : points) line.point += p / static_cast<double>(points.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Vec2& p : points) scatter += (p - line.point) * (p - line.point).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);
  line.direction = eig.eigenvectors().col(1).normalized();
  return line;
}

Extent MinAreaExtent(const std::vector<Vec2>& points) {
  const std::vector<Vec2> hull = ConvexHull(points);
  Extent best;
  double best_area = INFINITY;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Vec2 d = hull[(i + 1) % hull.size()] - hull[i];
    if (d.norm() < 1e-15) continue;
    const Vec2 u = d.normalized(), v(-u.y(), u.x());
    double lo_u = INFINITY, hi_u = -INFINITY, lo_v = INFINITY, hi_v = -INFINITY;
    for (const Vec2& p : hull) {
      lo_u = std::min(lo_u, p.dot(u)), hi_u = std::max(hi_u, p.dot(u));
      lo_v = std::min(lo_v, p.dot(v)), hi_v = std::max(hi_v, p.dot(v));
    }
    const double a = hi_u - lo_u, b = hi_v - lo_v;
    if (a * b < best_area) {
      best_area = a * b;
      best = {std::max(a, b), std::min(a, b)};
    }
  }
  return best;
}

}  // namespace aex::geometry
