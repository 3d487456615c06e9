#include "modeler/mesh_export.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace aex::modeler {

namespace {

using geometry::Vec2;

double Cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

bool SegmentsCross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = Cross(c, d, a), d2 = Cross(c, d, b), d3 = Cross(a, b, c), d4 = Cross(a, b, d);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

bool InTriangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  return Cross(a, b, p) > 0 && Cross(b, c, p) > 0 && Cross(c, a, p) > 0;
}

// Ear clipping of a counter-clockwise (weakly) simple polygon given as indices into `pts`.
void EarClip(std::vector<int> poly, const std::vector<Vec2>& pts, int plane,
             std::vector<Triangle>* out) {
  size_t guard = 0;
  while (poly.size() > 3 && guard < 10 * poly.size() * poly.size()) {
    ++guard;
    const size_t n = poly.size();
    bool clipped = false;
    for (size_t i = 0; i < n && !clipped; ++i) {
      const int a = poly[(i + n - 1) % n], b = poly[i], c = poly[(i + 1) % n];
      if (Cross(pts[a], pts[b], pts[c]) <= 0) continue;  // reflex or flat
      bool empty = true;
      for (size_t k = 0; k < n && empty; ++k) {
        const int q = poly[k];
        if (q == a || q == b || q == c) continue;
        if (pts[q] == pts[a] || pts[q] == pts[b] || pts[q] == pts[c]) continue;
        empty = !InTriangle(pts[q], pts[a], pts[b], pts[c]);
      }
      if (!empty) continue;
      out->push_back({{a, b, c}, plane});
      poly.erase(poly.begin() + static_cast<long>(i));
      clipped = true;
    }
    if (!clipped) {  // numerically stuck: drop the flattest vertex
      size_t flat = 0;
      double best = 1e300;
      for (size_t i = 0; i < n; ++i) {
        const double area =
            std::abs(Cross(pts[poly[(i + n - 1) % n]], pts[poly[i]], pts[poly[(i + 1) % n]]));
        if (area < best) best = area, flat = i;
      }
      poly.erase(poly.begin() + static_cast<long>(flat));
    }
  }
  if (poly.size() == 3 && Cross(pts[poly[0]], pts[poly[1]], pts[poly[2]]) > 0) {
    out->push_back({{poly[0], poly[1], poly[2]}, plane});
  }
}

}  // namespace

std::vector<Triangle> Triangulate(const Polyhedron& p) {
  std::vector<Triangle> out;
  // Group loops by plane: outer loops with the holes they contain.
  std::map<int, std::vector<const PolyFace*>> by_plane;
  for (const PolyFace& f : p.faces) by_plane[f.plane].push_back(&f);
  for (const auto& [plane, loops] : by_plane) {
    const auto& pl = p.planes[plane];
    const Vec3& n = pl.normal();
    const Vec3 u = (std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
    const Vec3 w = n.cross(u);
    std::vector<Vec2> pts(p.vertices.size());
    for (const PolyFace* f : loops) {
      for (int v : f->loop) pts[v] = Vec2(p.vertices[v].dot(u), p.vertices[v].dot(w));
    }
    for (const PolyFace* outer : loops) {
      if (outer->is_hole) continue;
      std::vector<int> poly = outer->loop;
      geometry::Polygon2 outline;
      {
        std::vector<Vec2> o;
        for (int v : outer->loop) o.push_back(pts[v]);
        outline = geometry::Polygon2(std::move(o));
      }
      for (const PolyFace* hole : loops) {
        if (!hole->is_hole || !outline.Contains(pts[hole->loop[0]])) continue;
        // Bridge: the closest pair (outer vertex, hole vertex) whose segment crosses nothing.
        int best_i = -1, best_j = -1;
        double best_d = 1e300;
        for (size_t i = 0; i < poly.size(); ++i) {
          for (size_t j = 0; j < hole->loop.size(); ++j) {
            const Vec2 a = pts[poly[i]], b = pts[hole->loop[j]];
            const double d = (a - b).squaredNorm();
            if (d >= best_d) continue;
            bool clear = true;
            for (const PolyFace* f : loops) {
              for (size_t k = 0; k < f->loop.size() && clear; ++k) {
                clear =
                    !SegmentsCross(a, b, pts[f->loop[k]], pts[f->loop[(k + 1) % f->loop.size()]]);
              }
            }
            if (clear) best_d = d, best_i = static_cast<int>(i), best_j = static_cast<int>(j);
          }
        }
        if (best_i < 0) continue;
        std::vector<int> spliced(poly.begin(), poly.begin() + best_i + 1);
        const size_t m = hole->loop.size();
        for (size_t k = 0; k <= m; ++k) spliced.push_back(hole->loop[(best_j + k) % m]);
        spliced.insert(spliced.end(), poly.begin() + best_i, poly.end());
        poly = std::move(spliced);
      }
      EarClip(poly, pts, plane, &out);
    }
  }
  return out;
}

namespace {
bool HasHoles(const Polyhedron& p) {
  return std::any_of(p.faces.begin(), p.faces.end(), [](const PolyFace& f) { return f.is_hole; });
}
}  // namespace

std::string ToObj(const Polyhedron& p, const std::string& name) {
  std::ostringstream out;
  out.precision(9);
  out << "# aex half-space model, metres\no " << name << "\n";
  for (const Vec3& v : p.vertices) out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  if (HasHoles(p)) {
    for (const Triangle& t : Triangulate(p)) {
      out << "f " << t.vertices[0] + 1 << " " << t.vertices[1] + 1 << " " << t.vertices[2] + 1
          << "\n";
    }
  } else {
    for (const PolyFace& f : p.faces) {
      out << "f";
      for (int v : f.loop) out << " " << v + 1;
      out << "\n";
    }
  }
  return out.str();
}

std::string ToPly(const Polyhedron& p) {
  std::vector<std::vector<int>> faces;
  if (HasHoles(p)) {
    for (const Triangle& t : Triangulate(p))
      faces.push_back({t.vertices.begin(), t.vertices.end()});
  } else {
    for (const PolyFace& f : p.faces) faces.push_back(f.loop);
  }
  std::ostringstream out;
  out.precision(9);
  out << "ply\nformat ascii 1.0\ncomment aex half-space model, metres\nelement vertex "
      << p.vertices.size() << "\nproperty double x\nproperty double y\nproperty double z\n"
      << "element face " << faces.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Vec3& v : p.vertices) out << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& f : faces) {
    out << f.size();
    for (int v : f) out << " " << v;
    out << "\n";
  }
  return out.str();
}

std::string ToStl(const Polyhedron& p, const std::string& name) {
  std::ostringstream out;
  out.precision(9);
  out << "solid " << name << "\n";
  for (const Triangle& t : Triangulate(p)) {
    const Vec3& n = p.planes[t.plane].normal();
    out << "  facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n    outer loop\n";
    for (int v : t.vertices) {
      const Vec3& x = p.vertices[v];
      out << "      vertex " << x.x() << " " << x.y() << " " << x.z() << "\n";
    }
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid " << name << "\n";
  return out.str();
}

}  // namespace aex::modeler
