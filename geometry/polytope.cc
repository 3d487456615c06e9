#include "geometry/polytope.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace aex::geometry {

ConvexPolytope ConvexPolytope::FromBox(const Box3& box) {
  ConvexPolytope p;
  if (box.empty()) return p;
  const Vec3& lo = box.min();
  const Vec3& hi = box.max();
  for (int i = 0; i < 8; ++i) {
    p.vertices_.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                             i & 4 ? hi.z() : lo.z());
  }
  // Loops counter-clockwise seen from outside.
  struct Side {
    Vec3 n;
    double d;
    std::vector<int> loop;
  };
  const Side sides[6] = {
      {{-1, 0, 0}, -lo.x(), {0, 4, 6, 2}}, {{1, 0, 0}, hi.x(), {1, 3, 7, 5}},
      {{0, -1, 0}, -lo.y(), {0, 1, 5, 4}}, {{0, 1, 0}, hi.y(), {2, 6, 7, 3}},
      {{0, 0, -1}, -lo.z(), {0, 2, 3, 1}}, {{0, 0, 1}, hi.z(), {4, 5, 7, 6}},
  };
  p.alive_.assign(8, 1);
  for (int i = 0; i < 6; ++i) {
    p.faces_.push_back(Face{kBoxFaceBase - i, *Plane::Create(sides[i].n, sides[i].d), sides[i].loop});
  }
  return p;
}

bool ConvexPolytope::Clip(const Plane& plane, int id, double eps) {
  if (faces_.empty()) return false;
  const size_t n = vertices_.size();
  // -1 inside, 0 on, +1 outside.
  std::vector<signed char> side(n);
  std::vector<double> dist(n);
  bool any_out = false, any_in = false;
  for (size_t v = 0; v < n; ++v) {
    const double s = plane.SignedDistance(vertices_[v]);
    dist[v] = s;
    side[v] = s > eps ? 1 : (s < -eps ? -1 : 0);
  }
  // Only live vertices count (dropped ones linger until Compact()).
  for (size_t v = 0; v < n; ++v) {
    if (!alive_[v]) continue;
    any_out |= side[v] > 0;
    any_in |= side[v] < 0;
  }
  if (!any_out) {
    // A box face that the plane lies on is that plane's face from now on.
    bool took = false;
    for (Face& f : faces_) {
      if (f.id >= 0 || f.plane.normal().dot(plane.normal()) < 1.0 - 1e-12) continue;
      bool on = true;
      for (int v : f.loop) on &= side[v] == 0;
      if (on) {
        f.id = id;
        f.plane = plane;
        took = true;
      }
    }
    return took;
  }
  if (!any_in) {  // nothing is strictly inside: empty (or flat)
    faces_.clear();
    vertices_.clear();
    alive_.clear();
    unused_ = 0;
    return true;
  }

  std::unordered_map<uint64_t, int> cut;  // edge (a, b), a < b -> new vertex
  auto cut_vertex = [&](int a, int b) {
    const uint64_t key = (static_cast<uint64_t>(std::min(a, b)) << 32) |
                         static_cast<uint32_t>(std::max(a, b));
    auto it = cut.find(key);
    if (it != cut.end()) return it->second;
    const double t = dist[a] / (dist[a] - dist[b]);
    vertices_.push_back(vertices_[a] + t * (vertices_[b] - vertices_[a]));
    alive_.push_back(1);
    const int v = static_cast<int>(vertices_.size()) - 1;
    cut.emplace(key, v);
    return v;
  };

  std::vector<Face> kept;
  kept.reserve(faces_.size() + 1);
  std::vector<int> cap;  // vertices on the new face
  for (Face& f : faces_) {
    bool out = false;
    for (int v : f.loop) out |= side[v] > 0;
    if (!out) {
      for (int v : f.loop) {
        if (side[v] == 0) cap.push_back(v);
      }
      kept.push_back(std::move(f));
      continue;
    }
    std::vector<int> loop;
    const size_t m = f.loop.size();
    for (size_t i = 0; i < m; ++i) {
      const int a = f.loop[i];
      const int b = f.loop[(i + 1) % m];
      if (side[a] <= 0) loop.push_back(a);
      if (side[a] == 0) cap.push_back(a);
      if ((side[a] < 0 && side[b] > 0) || (side[a] > 0 && side[b] < 0)) {
        const int c = cut_vertex(a, b);
        loop.push_back(c);
        cap.push_back(c);
      }
    }
    if (loop.size() >= 3) {
      f.loop = std::move(loop);
      kept.push_back(std::move(f));
    }
  }
  for (size_t v = 0; v < n; ++v) {
    if (alive_[v] && side[v] > 0) {
      alive_[v] = 0;
      ++unused_;
    }
  }
  faces_ = std::move(kept);

  // The new face: its vertices, ordered by angle about their centroid (it is convex).
  std::sort(cap.begin(), cap.end());
  cap.erase(std::unique(cap.begin(), cap.end()), cap.end());
  // On-vertices count only if a kept face still uses them.
  std::vector<char> in_use(vertices_.size(), 0);
  for (const Face& f : faces_) {
    for (int v : f.loop) in_use[v] = 1;
  }
  cap.erase(std::remove_if(cap.begin(), cap.end(), [&](int v) { return !in_use[v]; }), cap.end());
  if (cap.size() >= 3) {
    Vec3 c = Vec3::Zero();
    for (int v : cap) c += vertices_[v];
    c /= static_cast<double>(cap.size());
    const Vec3& nrm = plane.normal();
    const Vec3 u = (std::abs(nrm.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(nrm).normalized();
    const Vec3 w = nrm.cross(u);
    std::vector<std::pair<double, int>> by_angle;
    for (int v : cap) {
      const Vec3 r = vertices_[v] - c;
      by_angle.emplace_back(std::atan2(r.dot(w), r.dot(u)), v);
    }
    std::sort(by_angle.begin(), by_angle.end());
    Face f{id, plane, {}};
    for (const auto& [angle, v] : by_angle) f.loop.push_back(v);
    faces_.push_back(std::move(f));
  }
  if (unused_ > vertices_.size() / 2) Compact();
  return true;
}

void ConvexPolytope::Compact() {
  std::vector<int> remap(vertices_.size(), -1);
  std::vector<Vec3> kept;
  for (Face& f : faces_) {
    for (int& v : f.loop) {
      if (remap[v] < 0) {
        remap[v] = static_cast<int>(kept.size());
        kept.push_back(vertices_[v]);
      }
      v = remap[v];
    }
  }
  vertices_ = std::move(kept);
  alive_.assign(vertices_.size(), 1);
  unused_ = 0;
}

void ConvexPolytope::MergeCloseVertices(double tolerance) {
  CollapseEdges([&](int a, int b) { return (vertices_[a] - vertices_[b]).norm() <= tolerance; });
}

void ConvexPolytope::CollapseEdges(const std::function<bool(int, int)>& collapse) {
  Compact();
  const size_t n = vertices_.size();
  std::vector<int> root(n);
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](int v) {
    while (root[v] != v) v = root[v] = root[root[v]];
    return v;
  };
  // Only vertices joined by an edge merge: a short edge collapses.
  for (const Face& f : faces_) {
    for (size_t i = 0; i < f.loop.size(); ++i) {
      const int a = f.loop[i], b = f.loop[(i + 1) % f.loop.size()];
      if (collapse(a, b)) root[find(a)] = find(b);
    }
  }
  std::vector<Vec3> sum(n, Vec3::Zero());
  std::vector<int> count(n, 0);
  for (size_t v = 0; v < n; ++v) {
    sum[find(static_cast<int>(v))] += vertices_[v];
    ++count[find(static_cast<int>(v))];
  }
  for (size_t v = 0; v < n; ++v) {
    const int r = find(static_cast<int>(v));
    vertices_[v] = sum[r] / count[r];
  }
  std::vector<Face> kept;
  for (Face& f : faces_) {
    std::vector<int> loop;
    for (int v : f.loop) {
      const int r = find(v);
      if (loop.empty() || loop.back() != r) loop.push_back(r);
    }
    while (loop.size() > 1 && loop.front() == loop.back()) loop.pop_back();
    if (loop.size() >= 3) {
      f.loop = std::move(loop);
      kept.push_back(std::move(f));
    }
  }
  faces_ = std::move(kept);
  Compact();
}

double ConvexPolytope::Volume() const {
  double six_v = 0.0;
  for (const Face& f : faces_) {
    const Vec3& a = vertices_[f.loop[0]];
    for (size_t i = 1; i + 1 < f.loop.size(); ++i) {
      six_v += a.dot(vertices_[f.loop[i]].cross(vertices_[f.loop[i + 1]]));
    }
  }
  return six_v / 6.0;
}

Box3 ConvexPolytope::Bounds() const {
  Box3 b;
  for (const Face& f : faces_) {
    for (int v : f.loop) b.Extend(vertices_[v]);
  }
  return b;
}

bool ConvexPolytope::TouchesBox() const {
  return std::any_of(faces_.begin(), faces_.end(), [](const Face& f) { return f.id < 0; });
}

}  // namespace aex::geometry
