#include "geometry/polytope.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "geometry/polyhedron.h"

namespace aex::geometry {

namespace {

// A number that grows with the angle of (x, y) about the origin, in [0, 4): cheaper than
// atan2 and good for sorting by angle.
double PseudoAngle(double x, double y) {
  const double d = std::abs(x) + std::abs(y);
  if (d == 0.0) return 0.0;
  const double t = y / d;  // in [-1, 1]
  return x >= 0 ? (t >= 0 ? t : 4.0 + t) : 2.0 - t;
}

}  // namespace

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
  for (int i = 0; i < 6; ++i) {
    p.faces_.push_back(
        Face{kBoxFaceBase - i, *Plane::Create(sides[i].n, sides[i].d), sides[i].loop});
  }
  p.live_faces_ = 6;
  p.alive_.assign(8, 1);
  p.RebuildIncidence();
  return p;
}

void ConvexPolytope::Clear() {
  vertices_.clear();
  faces_.clear();
  alive_.clear();
  incident_.clear();
  dist_.clear();
  stamp_.clear();
  queued_.clear();
  face_mark_.clear();
  live_faces_ = unused_ = dead_faces_ = 0;
  hint_ = 0;
}

void ConvexPolytope::RebuildIncidence() {
  incident_.assign(vertices_.size(), SmallIntList());
  for (size_t f = 0; f < faces_.size(); ++f) {
    for (int v : faces_[f].loop) incident_[v].push_back(static_cast<int>(f));
  }
}

double ConvexPolytope::Distance(const Plane& plane, int v) {
  if (stamp_[v] != clip_) {
    stamp_[v] = clip_;
    dist_[v] = plane.SignedDistance(vertices_[v]);
  }
  return dist_[v];
}

void ConvexPolytope::Neighbours(int v, std::vector<int>* out) const {
  out->clear();
  for (int f : incident_[v]) {
    const auto& loop = faces_[f].loop;
    const size_t m = loop.size();
    for (size_t i = 0; i < m; ++i) {
      if (loop[i] != v) continue;
      out->push_back(loop[(i + 1) % m]);
      out->push_back(loop[(i + m - 1) % m]);
      break;
    }
  }
}

int ConvexPolytope::Farthest(const Plane& plane, int v) {
  std::vector<int> around;
  for (;;) {
    const double here = Distance(plane, v);
    Neighbours(v, &around);
    int best = v;
    double best_d = here;
    for (int u : around) {
      const double d = Distance(plane, u);
      if (d > best_d) best_d = d, best = u;
    }
    if (best == v) return v;
    v = best;
  }
}

bool ConvexPolytope::Clip(const Plane& plane, int id, double eps) {
  if (empty()) return false;
  ++clip_;
  dist_.resize(vertices_.size());
  stamp_.resize(vertices_.size(), 0);
  if (clip_ == 0) {  // the stamp counter wrapped: forget every stamp
    std::fill(stamp_.begin(), stamp_.end(), 0);
    std::fill(queued_.begin(), queued_.end(), 0);
    std::fill(face_mark_.begin(), face_mark_.end(), 0);
    clip_ = 1;
  }
  if (hint_ < 0 || static_cast<size_t>(hint_) >= vertices_.size() || !alive_[hint_]) {
    hint_ = static_cast<int>(std::find(alive_.begin(), alive_.end(), 1) - alive_.begin());
  }
  // Start the walk from the best of a few vertices spread over the list: the walk is then
  // short, whichever way the plane faces.
  int start = hint_;
  {
    const size_t stride = std::max<size_t>(1, vertices_.size() / 24);
    double best = Distance(plane, start);
    for (size_t v = 0; v < vertices_.size(); v += stride) {
      if (!alive_[v]) continue;
      const double d = Distance(plane, static_cast<int>(v));
      if (d > best) best = d, start = static_cast<int>(v);
    }
  }
  const int top = Farthest(plane, start);
  auto side = [&](int v) {
    const double s = Distance(plane, v);
    return s > eps ? 1 : (s < -eps ? -1 : 0);
  };

  if (side(top) <= 0) {
    // Nothing is beyond the plane. A box face that lies on it becomes the plane's face.
    bool took = false;
    if (side(top) == 0) {
      for (int f : incident_[top]) {
        Face& face = faces_[f];
        if (face.id >= 0 || face.plane.normal().dot(plane.normal()) < 1.0 - 1e-12) continue;
        bool on = true;
        for (int v : face.loop) on &= side(v) == 0;
        if (on) {
          face.id = id;
          face.plane = plane;
          took = true;
        }
      }
    }
    return took;
  }

  // Every vertex beyond the plane: they are connected, so a search from the farthest finds
  // them all. The faces around them are the ones to rebuild.
  std::vector<int>& out = scratch_out_;
  std::vector<int>& around = scratch_around_;
  std::vector<int>& affected = scratch_affected_;
  out.assign(1, top);
  affected.clear();
  {
    // Marks stamped with this clip's number need no clearing between clips.
    queued_.resize(vertices_.size(), 0);
    face_mark_.resize(faces_.size(), 0);
    queued_[top] = clip_;
    for (size_t i = 0; i < out.size(); ++i) {
      Neighbours(out[i], &around);
      for (int u : around) {
        if (queued_[u] != clip_ && side(u) > 0) {
          queued_[u] = clip_;
          out.push_back(u);
        }
      }
    }
    for (int v : out) {
      for (int f : incident_[v]) {
        if (face_mark_[f] != clip_) {
          face_mark_[f] = clip_;
          affected.push_back(f);
        }
      }
    }
  }
  if (out.size() == vertices_.size() - unused_) {  // everything is cut away
    Clear();
    return true;
  }

  // Edge (a, b), a < b -> its new vertex. A clip cuts few edges: a list searched linearly.
  std::vector<std::pair<uint64_t, int>>& cut = scratch_cut_;
  cut.clear();
  auto cut_vertex = [&](int a, int b) {
    const uint64_t key =
        (static_cast<uint64_t>(std::min(a, b)) << 32) | static_cast<uint32_t>(std::max(a, b));
    for (const auto& [k, v] : cut) {
      if (k == key) return v;
    }
    const double da = Distance(plane, a), db = Distance(plane, b);
    const double t = da / (da - db);
    vertices_.push_back(vertices_[a] + t * (vertices_[b] - vertices_[a]));
    alive_.push_back(1);
    incident_.emplace_back();
    dist_.push_back(0.0);
    stamp_.push_back(clip_);
    const int v = static_cast<int>(vertices_.size()) - 1;
    cut.emplace_back(key, v);
    return v;
  };

  const int cap_face = static_cast<int>(faces_.size());
  std::vector<int>& cap = scratch_cap_;
  std::vector<int>& loop = scratch_loop_;
  cap.clear();
  for (int f : affected) {
    Face& face = faces_[f];
    loop.clear();
    const size_t m = face.loop.size();
    for (size_t i = 0; i < m; ++i) {
      const int a = face.loop[i];
      const int b = face.loop[(i + 1) % m];
      const int sa = side(a), sb = side(b);
      if (sa <= 0) loop.push_back(a);
      if (sa == 0) cap.push_back(a);
      if ((sa < 0 && sb > 0) || (sa > 0 && sb < 0)) {
        const int c = cut_vertex(a, b);
        loop.push_back(c);
        cap.push_back(c);
      }
    }
    // The face's old vertices forget it; the kept ones learn it again below.
    for (int v : face.loop) incident_[v].erase(f);
    if (loop.size() >= 3) {
      face.loop.assign(loop.begin(), loop.end());
    } else {
      face.loop.clear();
      --live_faces_;
      ++dead_faces_;
    }
    for (int v : face.loop) incident_[v].push_back(f);
  }
  for (int v : out) {
    alive_[v] = 0;
    incident_[v].clear();
    ++unused_;
  }

  // The new face: the cut vertices and the on-plane ones still in use, ordered by angle
  // about their centroid (it is convex).
  std::sort(cap.begin(), cap.end());
  cap.erase(std::unique(cap.begin(), cap.end()), cap.end());
  cap.erase(std::remove_if(cap.begin(), cap.end(), [&](int v) { return incident_[v].empty(); }),
            cap.end());
  if (cap.size() >= 3) {
    Vec3 c = Vec3::Zero();
    for (int v : cap) c += vertices_[v];
    c /= static_cast<double>(cap.size());
    const Vec3& nrm = plane.normal();
    const Vec3 u =
        (std::abs(nrm.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(nrm).normalized();
    const Vec3 w = nrm.cross(u);
    std::vector<std::pair<double, int>>& by_angle = scratch_angle_;
    by_angle.clear();
    for (int v : cap) {
      const Vec3 r = vertices_[v] - c;
      by_angle.emplace_back(PseudoAngle(r.dot(u), r.dot(w)), v);
    }
    std::sort(by_angle.begin(), by_angle.end());
    Face face{id, plane, {}};
    for (const auto& [angle, v] : by_angle) {
      face.loop.push_back(v);
      incident_[v].push_back(cap_face);
    }
    faces_.push_back(std::move(face));
    ++live_faces_;
    hint_ = cap.front();
  }
  if (live_faces_ < 4) {  // flat or gone
    Clear();
    return true;
  }
  if (unused_ > vertices_.size() / 2 || dead_faces_ > faces_.size() / 2) Compact();
  return true;
}

void ConvexPolytope::Compact() {
  std::vector<int> remap(vertices_.size(), -1);
  std::vector<Vec3> kept;
  std::vector<Face> live;
  live.reserve(live_faces_);
  for (Face& f : faces_) {
    if (f.loop.empty()) continue;
    for (int& v : f.loop) {
      if (remap[v] < 0) {
        remap[v] = static_cast<int>(kept.size());
        kept.push_back(vertices_[v]);
      }
      v = remap[v];
    }
    live.push_back(std::move(f));
  }
  vertices_ = std::move(kept);
  faces_ = std::move(live);
  alive_.assign(vertices_.size(), 1);
  dist_.assign(vertices_.size(), 0.0);
  stamp_.assign(vertices_.size(), 0);
  queued_.assign(vertices_.size(), 0);
  face_mark_.assign(faces_.size(), 0);
  clip_ = 0;
  live_faces_ = faces_.size();
  unused_ = dead_faces_ = 0;
  hint_ = 0;
  RebuildIncidence();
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
  for (Face& f : faces_) {
    std::vector<int> loop;
    for (int v : f.loop) {
      const int r = find(v);
      if (loop.empty() || loop.back() != r) loop.push_back(r);
    }
    while (loop.size() > 1 && loop.front() == loop.back()) loop.pop_back();
    if (loop.size() < 3) loop.clear();
    if (loop.empty() && !f.loop.empty()) --live_faces_;
    f.loop = std::move(loop);
  }
  Compact();
}

double ConvexPolytope::Volume() const {
  double six_v = 0.0;
  for (const Face& f : faces_) six_v += SixfoldConeVolume(vertices_, f.loop);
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
  return std::any_of(faces_.begin(), faces_.end(),
                     [](const Face& f) { return f.id < 0 && !f.loop.empty(); });
}

}  // namespace aex::geometry
