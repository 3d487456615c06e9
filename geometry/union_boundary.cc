#include "geometry/union_boundary.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace aex::geometry {

namespace {

using Poly2 = std::vector<Vec2>;

double Cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Strictly inside a counter-clockwise convex polygon.
bool InsideConvex(const Poly2& poly, const Vec2& p) {
  const size_t n = poly.size();
  for (size_t i = 0; i < n; ++i) {
    if (Cross2(poly[(i + 1) % n] - poly[i], p - poly[i]) <= 0.0) return false;
  }
  return n >= 3;
}

// Makes a convex polygon counter-clockwise.
void MakeCcw(Poly2* poly) {
  double area = 0.0;
  for (size_t i = 0; i < poly->size(); ++i)
    area += Cross2((*poly)[i], (*poly)[(i + 1) % poly->size()]);
  if (area < 0) std::reverse(poly->begin(), poly->end());
}

struct Frame {
  Vec3 origin, u, w;  // u, w span the plane; u x w is the outward normal
  Vec2 To2(const Vec3& x) const { return Vec2((x - origin).dot(u), (x - origin).dot(w)); }
  Vec3 To3(const Vec2& p) const { return origin + p.x() * u + p.y() * w; }
};

Frame MakeFrame(const Plane& plane) {
  const Vec3& n = plane.normal();
  const Vec3 u = (std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
  return Frame{plane.offset() * n, u, n.cross(u)};
}

struct Segment2 {
  Vec2 a, b;
};

// The region of the plane that is boundary: inside some add polygon, inside no subtract one.
// Returns its loops, counter-clockwise outer ones and clockwise holes, collinear points removed.
std::vector<Poly2> RegionLoops(const std::vector<Poly2>& add, const std::vector<Poly2>& sub,
                               double tol) {
  std::vector<Segment2> edges;
  for (const auto* set : {&add, &sub}) {
    for (const Poly2& p : *set) {
      for (size_t i = 0; i < p.size(); ++i) edges.push_back({p[i], p[(i + 1) % p.size()]});
    }
  }
  // Split every edge where another crosses or touches it.
  std::vector<Segment2> pieces;
  for (size_t i = 0; i < edges.size(); ++i) {
    const Vec2 a = edges[i].a, d = edges[i].b - edges[i].a;
    const double len2 = d.squaredNorm();
    if (len2 <= tol * tol) continue;
    std::vector<double> cuts = {0.0, 1.0};
    for (size_t j = 0; j < edges.size(); ++j) {
      if (j == i) continue;
      const Vec2 c = edges[j].a, e = edges[j].b - edges[j].a;
      const double denom = Cross2(d, e);
      // Endpoints of j on segment i (covers touching and collinear overlaps).
      for (const Vec2& q : {edges[j].a, edges[j].b}) {
        const double t = (q - a).dot(d) / len2;
        if (t > 0 && t < 1 && std::abs(Cross2(d, q - a)) / std::sqrt(len2) <= tol)
          cuts.push_back(t);
      }
      if (std::abs(denom) > 1e-15 * std::sqrt(len2 * e.squaredNorm())) {
        const double t = Cross2(c - a, e) / denom;
        const double s = Cross2(c - a, d) / denom;
        if (t > 0 && t < 1 && s >= 0 && s <= 1) cuts.push_back(t);
      }
    }
    std::sort(cuts.begin(), cuts.end());
    for (size_t k = 0; k + 1 < cuts.size(); ++k) {
      const Vec2 p = a + cuts[k] * d, q = a + cuts[k + 1] * d;
      if ((q - p).norm() > tol) pieces.push_back({p, q});
    }
  }
  // Snap end points together so that loops close.
  std::vector<Vec2> points;
  auto snap = [&](const Vec2& p) {
    for (size_t i = 0; i < points.size(); ++i) {
      if ((points[i] - p).norm() <= tol) return static_cast<int>(i);
    }
    points.push_back(p);
    return static_cast<int>(points.size()) - 1;
  };
  auto inside = [&](const Vec2& p) {
    bool in = false;
    for (const Poly2& poly : add) in |= InsideConvex(poly, p);
    if (!in) return false;
    for (const Poly2& poly : sub) {
      if (InsideConvex(poly, p)) return false;
    }
    return true;
  };
  // Boundary pieces, directed with the region on their left, each once.
  std::map<std::pair<int, int>, bool> directed;
  const double probe = std::max(tol * 10.0, 1e-9);
  for (const Segment2& s : pieces) {
    const int ia = snap(s.a), ib = snap(s.b);
    if (ia == ib || directed.count({ia, ib}) || directed.count({ib, ia})) continue;
    const Vec2 dir = (s.b - s.a).normalized();
    const Vec2 left(-dir.y(), dir.x());
    const Vec2 mid = 0.5 * (s.a + s.b);
    const bool l = inside(mid + probe * left), r = inside(mid - probe * left);
    if (l == r) continue;
    if (l)
      directed[{ia, ib}] = true;
    else
      directed[{ib, ia}] = true;
  }
  // Chain into loops; at a vertex with several ways on, take the sharpest left turn so that
  // loops that touch at a point stay apart.
  std::multimap<int, int> next;
  for (const auto& [edge, unused] : directed) next.emplace(edge.first, edge.second);
  std::vector<Poly2> loops;
  while (!next.empty()) {
    auto start = next.begin();
    const int first = start->first;
    std::vector<int> loop = {first};
    int from = first, to = start->second;
    next.erase(start);
    while (to != first) {
      loop.push_back(to);
      auto range = next.equal_range(to);
      if (range.first == range.second) break;  // open chain: tolerance trouble; drop it
      auto best = range.first;
      double best_turn = -10.0;
      const Vec2 in = (points[to] - points[from]).normalized();
      for (auto it = range.first; it != range.second; ++it) {
        const Vec2 out = (points[it->second] - points[to]).normalized();
        const double turn = std::atan2(Cross2(in, out), in.dot(out));
        if (turn > best_turn) best_turn = turn, best = it;
      }
      from = to;
      to = best->second;
      next.erase(best);
    }
    if (to != first || loop.size() < 3) continue;
    // Drop collinear points.
    Poly2 poly;
    const size_t n = loop.size();
    for (size_t i = 0; i < n; ++i) {
      const Vec2& p = points[loop[(i + n - 1) % n]];
      const Vec2& c = points[loop[i]];
      const Vec2& q = points[loop[(i + 1) % n]];
      const double twice_area = std::abs(Cross2(c - p, q - c));
      if (twice_area > tol * std::max((q - p).norm(), tol)) poly.push_back(c);
    }
    if (poly.size() >= 3) loops.push_back(std::move(poly));
  }
  return loops;
}

// The convex polygon where `cell` crosses `plane`, in 2-D; empty when it does not cross it
// with interior on both sides.
Poly2 CrossSection(const ConvexPolytope& cell, const Plane& plane, const Frame& frame, double tol) {
  double lo = 0, hi = 0;
  for (const auto& f : cell.faces()) {
    for (int v : f.loop) {
      const double s = plane.SignedDistance(cell.vertices()[v]);
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
  }
  Poly2 points;
  if (lo > -tol || hi < tol) return points;
  for (const auto& f : cell.faces()) {
    const size_t n = f.loop.size();
    for (size_t i = 0; i < n; ++i) {
      const Vec3& a = cell.vertices()[f.loop[i]];
      const Vec3& b = cell.vertices()[f.loop[(i + 1) % n]];
      const double sa = plane.SignedDistance(a), sb = plane.SignedDistance(b);
      if (std::abs(sa) <= tol) points.push_back(frame.To2(a));
      if ((sa < -tol && sb > tol) || (sa > tol && sb < -tol)) {
        points.push_back(frame.To2(a + sa / (sa - sb) * (b - a)));
      }
    }
  }
  if (points.size() < 3) return {};
  Vec2 c = Vec2::Zero();
  for (const Vec2& p : points) c += p;
  c /= static_cast<double>(points.size());
  std::sort(points.begin(), points.end(), [&](const Vec2& a, const Vec2& b) {
    return std::atan2(a.y() - c.y(), a.x() - c.x()) < std::atan2(b.y() - c.y(), b.x() - c.x());
  });
  Poly2 unique;
  for (const Vec2& p : points) {
    if (unique.empty() || (unique.back() - p).norm() > tol) unique.push_back(p);
  }
  while (unique.size() > 1 && (unique.front() - unique.back()).norm() <= tol) unique.pop_back();
  return unique.size() >= 3 ? unique : Poly2();
}

}  // namespace

Result<Polyhedron> UnionBoundary(std::span<const ConvexPolytope> cells, double tol) {
  if (cells.empty()) return InvalidArgument("a union needs at least one cell");
  for (size_t i = 0; i < cells.size(); ++i) {
    if (cells[i].empty()) return InvalidArgument("cell " + std::to_string(i) + " is empty");
  }
  // Distinct planes, each face of a cell assigned to one with a side (+1 same way, -1 opposite).
  struct CellFace {
    size_t cell;
    int plane;
    int side;
    Poly2 polygon;  // filled per plane below
    std::vector<Vec3> points;
  };
  std::vector<Plane> planes;
  std::vector<CellFace> faces;
  const double cos_tol = 1.0 - 1e-9;
  for (size_t c = 0; c < cells.size(); ++c) {
    for (const auto& f : cells[c].faces()) {
      if (f.loop.size() < 3) continue;
      int plane = -1, side = 1;
      for (size_t p = 0; p < planes.size() && plane < 0; ++p) {
        const double dot = planes[p].normal().dot(f.plane.normal());
        if (dot > cos_tol && std::abs(planes[p].offset() - f.plane.offset()) <= tol)
          plane = static_cast<int>(p);
        if (dot < -cos_tol && std::abs(planes[p].offset() + f.plane.offset()) <= tol) {
          plane = static_cast<int>(p);
          side = -1;
        }
      }
      if (plane < 0) {
        planes.push_back(f.plane);
        plane = static_cast<int>(planes.size()) - 1;
      }
      CellFace cf{c, plane, side, {}, {}};
      for (int v : f.loop) cf.points.push_back(cells[c].vertices()[v]);
      faces.push_back(std::move(cf));
    }
  }

  Polyhedron out;
  // Vertices are welded across faces as they are made.
  auto weld = [&](const Vec3& x) {
    for (size_t i = 0; i < out.vertices.size(); ++i) {
      if ((out.vertices[i] - x).norm() <= 10 * tol) return static_cast<int>(i);
    }
    out.vertices.push_back(x);
    return static_cast<int>(out.vertices.size()) - 1;
  };
  for (size_t p = 0; p < planes.size(); ++p) {
    for (int side : {1, -1}) {
      const Plane oriented = side > 0 ? planes[p] : planes[p].Flipped();
      const Frame frame = MakeFrame(oriented);
      std::vector<Poly2> add, sub;
      std::vector<char> has_face(cells.size(), 0);
      for (CellFace& f : faces) {
        if (f.plane != static_cast<int>(p)) continue;
        has_face[f.cell] = 1;
        Poly2 poly;
        for (const Vec3& x : f.points) poly.push_back(frame.To2(x));
        MakeCcw(&poly);
        (f.side == side ? add : sub).push_back(std::move(poly));
      }
      if (add.empty()) continue;
      for (size_t c = 0; c < cells.size(); ++c) {
        if (has_face[c]) continue;
        Poly2 section = CrossSection(cells[c], oriented, frame, tol);
        if (!section.empty()) {
          MakeCcw(&section);
          sub.push_back(std::move(section));
        }
      }
      const int plane_index = static_cast<int>(out.planes.size());
      bool used = false;
      for (const Poly2& loop : RegionLoops(add, sub, tol)) {
        double area = 0.0;
        for (size_t i = 0; i < loop.size(); ++i)
          area += Cross2(loop[i], loop[(i + 1) % loop.size()]);
        PolyFace face;
        face.plane = plane_index;
        face.is_hole = area < 0;
        for (const Vec2& q : loop) face.loop.push_back(weld(frame.To3(q)));
        out.faces.push_back(std::move(face));
        used = true;
      }
      if (used) out.planes.push_back(oriented);
    }
  }

  // A vertex of one face that lies inside an edge of another goes into that edge too.
  for (bool changed = true; changed;) {
    changed = false;
    for (PolyFace& f : out.faces) {
      for (size_t i = 0; i < f.loop.size() && !changed; ++i) {
        const Vec3& a = out.vertices[f.loop[i]];
        const Vec3& b = out.vertices[f.loop[(i + 1) % f.loop.size()]];
        const Vec3 d = b - a;
        const double len2 = d.squaredNorm();
        int best = -1;
        double best_t = 2.0;
        for (size_t v = 0; v < out.vertices.size(); ++v) {
          const double t = (out.vertices[v] - a).dot(d) / len2;
          if (t <= 1e-9 || t >= 1 - 1e-9) continue;
          if ((a + t * d - out.vertices[v]).norm() > 10 * tol) continue;
          if (t < best_t) best_t = t, best = static_cast<int>(v);
        }
        if (best >= 0) {
          f.loop.insert(f.loop.begin() + static_cast<long>(i) + 1, best);
          changed = true;
        }
      }
    }
  }
  return out;
}

}  // namespace aex::geometry
