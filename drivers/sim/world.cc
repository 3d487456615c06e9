#include "drivers/sim/world.h"

#include <algorithm>
#include <cmath>

#include "geometry/polytope.h"

namespace aex::drivers::sim {

namespace {

// Slab test of a ray against a box; the interval [t0, t1] it spends inside.
bool RayBox(const geometry::Ray& ray, const geometry::Box3& b, double max_t) {
  double t0 = 0, t1 = max_t;
  for (int a = 0; a < 3; ++a) {
    const double o = ray.origin()[a], d = ray.direction()[a];
    if (std::abs(d) < 1e-15) {
      if (o < b.min()[a] || o > b.max()[a]) return false;
      continue;
    }
    double ta = (b.min()[a] - o) / d, tb = (b.max()[a] - o) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

Result<World> World::Create(const Scene& scene) {
  World w;
  w.scene_ = scene;
  for (const SceneObject& o : scene.objects) {
    Result<std::vector<std::vector<geometry::Plane>>> cells = ConvexCells(o);
    if (!cells.ok()) return cells.status();
    Object obj;
    for (auto& planes : *cells) {
      geometry::ConvexPolytope p = geometry::ConvexPolytope::FromBox(
          geometry::Box3(Vec3::Constant(-100), Vec3::Constant(100)));
      for (size_t i = 0; i < planes.size(); ++i) p.Clip(planes[i], static_cast<int>(i), 1e-12);
      Cell c{std::move(planes), p.Bounds()};
      obj.bounds.Extend(c.bounds);
      obj.cells.push_back(std::move(c));
    }
    w.objects_.push_back(std::move(obj));
    w.offsets_.push_back(Vec3::Zero());
  }
  return w;
}

bool World::CastCell(const Cell& cell, const Vec3& shift, const geometry::Ray& ray, double max_t,
                     Hit* hit) const {
  const Vec3 o = ray.origin() - shift;
  const Vec3& d = ray.direction();
  double t_in = 0, t_out = max_t;
  int entering = -1;
  for (size_t i = 0; i < cell.planes.size(); ++i) {
    const auto& p = cell.planes[i];
    const double denom = p.normal().dot(d);
    const double dist = p.SignedDistance(o);
    if (std::abs(denom) < 1e-15) {
      if (dist > 0) return false;
      continue;
    }
    const double t = -dist / denom;
    if (denom < 0) {
      if (t > t_in) t_in = t, entering = static_cast<int>(i);
    } else {
      t_out = std::min(t_out, t);
    }
    if (t_in > t_out) return false;
  }
  if (entering < 0 || t_in >= max_t) return false;  // starts inside, or farther than needed
  hit->t = t_in;
  hit->point = ray.At(t_in);
  hit->normal = cell.planes[entering].normal();
  // Distance to the face's edges: how far inside the other half-spaces the point lies.
  double edge = 1e9;
  const Vec3 local = o + t_in * d;
  for (size_t i = 0; i < cell.planes.size(); ++i) {
    if (static_cast<int>(i) == entering) continue;
    edge = std::min(edge, -cell.planes[i].SignedDistance(local));
  }
  hit->edge_distance_m = std::max(0.0, edge);
  return true;
}

geometry::Box3 World::ObjectBounds(int k) const {
  return geometry::Box3(objects_[k].bounds.min() + offsets_[k],
                        objects_[k].bounds.max() + offsets_[k]);
}

std::optional<Hit> World::Cast(const geometry::Ray& ray, double max_t,
                               const std::vector<int>* only) const {
  Hit best;
  best.t = max_t;
  bool found = false;
  const size_t count = only ? only->size() : objects_.size();
  for (size_t n = 0; n < count; ++n) {
    const size_t k = only ? static_cast<size_t>((*only)[n]) : n;
    const geometry::Box3 b(objects_[k].bounds.min() + offsets_[k],
                           objects_[k].bounds.max() + offsets_[k]);
    if (!RayBox(ray, b, best.t)) continue;
    for (const Cell& c : objects_[k].cells) {
      Hit h;
      if (CastCell(c, offsets_[k], ray, best.t, &h)) {
        best = h;
        best.object = static_cast<int>(k);
        found = true;
      }
    }
  }
  // The table: the plane z = table inside the workspace's x, y.
  const double dz = ray.direction().z();
  if (dz < -1e-15) {
    const double t = (table_z() - ray.origin().z()) / dz;
    const Vec3 x = ray.At(t);
    const auto& ws = scene_.workspace;
    if (t >= 0 && t < best.t && x.x() >= ws.min().x() && x.x() <= ws.max().x() &&
        x.y() >= ws.min().y() && x.y() <= ws.max().y()) {
      best.t = t;
      best.point = x;
      best.normal = Vec3::UnitZ();
      best.object = -1;
      best.edge_distance_m = std::min(
          {x.x() - ws.min().x(), ws.max().x() - x.x(), x.y() - ws.min().y(), ws.max().y() - x.y()});
      found = true;
    }
  }
  if (!found) return std::nullopt;
  return best;
}

bool World::InsideObject(const Vec3& x, double margin, int* object) const {
  for (size_t k = 0; k < objects_.size(); ++k) {
    const Vec3 local = x - offsets_[k];
    if (!objects_[k].bounds.Contains(local, margin)) continue;
    for (const Cell& c : objects_[k].cells) {
      bool inside = true;
      for (const auto& p : c.planes) inside &= p.SignedDistance(local) <= margin;
      if (inside) {
        if (object) *object = static_cast<int>(k);
        return true;
      }
    }
  }
  return false;
}

double World::Depth(const Vec3& x, int* object) const {
  // Cast down from high above and compare with the surface found.
  const geometry::Ray down(Vec3(x.x(), x.y(), scene_.workspace.max().z() + 1.0), -Vec3::UnitZ());
  std::optional<Hit> hit = Cast(down, 10.0);
  if (!hit || hit->object < 0) return 0.0;
  if (object) *object = hit->object;
  return std::max(0.0, hit->point.z() - x.z());
}

void World::Shift(int object, const Vec3& shift) { offsets_[object] += shift; }

std::mt19937_64 World::Stream(const std::string& device) const {
  uint64_t h = 1469598103934665603ull;  // FNV-1a: the same on every build
  for (unsigned char c : device) h = (h ^ c) * 1099511628211ull;
  std::seed_seq seq{static_cast<uint32_t>(scene_.seed), static_cast<uint32_t>(scene_.seed >> 32),
                    static_cast<uint32_t>(h), static_cast<uint32_t>(h >> 32)};
  return std::mt19937_64(seq);
}

}  // namespace aex::drivers::sim
