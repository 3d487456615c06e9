#include "drivers/sim/reachability.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "drivers/sim/world.h"
#include "geometry/angles.h"
#include "geometry/polygon.h"

namespace aex::drivers::sim {

namespace {

using geometry::Degrees;
using geometry::Radians;

constexpr double kInset = 0.003;  // sample points this far inside a face's edges
constexpr size_t kMaxSamples = 40;

// At least kInset from every edge of the polygon.
bool FarFromEdges(const Vec2& q, const geometry::Polygon2& polygon) {
  const auto& w = polygon.vertices();
  for (size_t i = 0; i < w.size(); ++i) {
    if (geometry::SegmentDistance(q, w[i], w[(i + 1) % w.size()]) < kInset) return false;
  }
  return true;
}

// Points of the plane's faces at least kInset inside their edges, and the faces' area.
std::vector<Vec3> Samples(const geometry::Polyhedron& p, int plane, double* area) {
  const Vec3 n = p.planes[plane].normal();
  const auto [u, v] = geometry::PlaneBasis(n);
  std::vector<geometry::Polygon2> outer, holes;
  double offset = 0;
  for (const geometry::PolyFace& f : p.faces) {
    if (f.plane != plane) continue;
    std::vector<Vec2> flat;
    for (int i : f.loop) {
      flat.emplace_back(p.vertices[i].dot(u), p.vertices[i].dot(v));
      offset = p.vertices[i].dot(n);
    }
    (f.is_hole ? holes : outer).emplace_back(std::move(flat));
  }
  *area = 0;
  for (const auto& o : outer) *area += o.Area();
  for (const auto& h : holes) *area -= h.Area();
  std::vector<Vec3> points;
  for (const auto& o : outer) {
    const geometry::Box2 b = o.Bounds();
    const double step =
        std::max(0.002, std::max(b.max().x() - b.min().x(), b.max().y() - b.min().y()) / 12);
    for (double x = b.min().x() + step / 2; x < b.max().x(); x += step) {
      for (double y = b.min().y() + step / 2; y < b.max().y(); y += step) {
        const Vec2 q(x, y);
        if (!o.Contains(q)) continue;
        bool inside = FarFromEdges(q, o);
        for (const auto& h : holes) inside = inside && !h.Contains(q) && FarFromEdges(q, h);
        if (inside) points.push_back(x * u + y * v + offset * n);
      }
    }
  }
  if (points.size() > kMaxSamples) {
    std::vector<Vec3> some;
    for (size_t i = 0; i < kMaxSamples; ++i)
      some.push_back(points[i * points.size() / kMaxSamples]);
    points = std::move(some);
  }
  return points;
}

std::string Mm(double m) {
  std::ostringstream s;
  s.precision(0);
  s << std::fixed << m * 1000 << " mm";
  return s.str();
}

std::string Deg(double rad) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << Degrees(rad) << " deg";
  return s.str();
}

}  // namespace

Result<std::vector<ObjectReach>> Reachability(const Scene& scene, const Profiles& profiles) {
  Result<World> world = World::Create(scene);
  if (!world.ok()) return world.status();
  const Vec3 shoulder(profiles.robot("shoulder_x_m"), profiles.robot("shoulder_y_m"),
                      profiles.robot("shoulder_z_m"));
  const double reach_min = profiles.robot("reach_min_m"), reach_max = profiles.robot("reach_max_m");
  const double max_tilt = Radians(profiles.robot("max_tilt_deg"));
  const double tool_radius = profiles.robot("tool_radius_m");
  const double standoff = profiles.sensor("range", "standoff_m");
  const double span = profiles.sensor("range", "measuring_range_m");
  const double max_incidence = Radians(profiles.sensor("range", "max_incidence_deg"));
  const double distance = standoff + span / 2;
  // Where the laser may look from, as directions from the surface to the sensor: every tilt of
  // the tool up to its limit, every way round.
  std::vector<Vec3> views = {Vec3::UnitZ()};
  for (double tilt = Radians(7.5); tilt <= max_tilt + 1e-9; tilt += Radians(7.5)) {
    for (double az = 0; az < 2 * M_PI - 1e-9; az += Radians(15)) {
      views.emplace_back(std::sin(tilt) * std::cos(az), std::sin(tilt) * std::sin(az),
                         std::cos(tilt));
    }
  }
  const auto in_reach = [&](const Vec3& x, double* miss) {
    const double r = (x - shoulder).norm();
    *miss = std::max(r - reach_max, reach_min - r);
    return *miss <= 0;
  };

  std::vector<ObjectReach> out;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    Result<TruthObject> truth = GroundTruth(scene.objects[i]);
    if (!truth.ok()) return truth.status();
    const geometry::Polyhedron& p = truth->polyhedron;
    ObjectReach o;
    o.id = scene.objects[i].id;
    for (int plane : p.SurfacePlanes()) {
      FaceReach f;
      f.plane = plane;
      f.normal = p.planes[plane].normal();
      const std::vector<Vec3> points = Samples(p, plane, &f.area_m2);
      bool on_table = f.normal.z() < -0.999;
      for (const geometry::PolyFace& face : p.faces) {
        for (int v : face.loop) {
          if (face.plane == plane)
            on_table = on_table && p.vertices[v].z() < world->table_z() + 1e-4;
        }
      }
      if (on_table) {
        f.limit = "it rests on the table";
        o.faces.push_back(f);
        continue;
      }
      if (points.empty()) {
        f.limit = "no point of it is " + Mm(kInset) + " from its edges";
        o.faces.push_back(f);
        continue;
      }
      // The laser.
      double best_incidence = M_PI, least_miss = 1e9;
      int blocked_by = -2;
      for (const Vec3& view : views) {
        const double incidence = std::acos(std::clamp(view.dot(f.normal), -1.0, 1.0));
        best_incidence = std::min(best_incidence, incidence);
        if (incidence > max_incidence) continue;
        for (const Vec3& x : points) {
          const Vec3 sensor = x + distance * view;
          double miss = 0;
          if (!in_reach(sensor, &miss)) {
            least_miss = std::min(least_miss, miss);
            continue;
          }
          int inside = -1;
          if (world->InsideObject(sensor, tool_radius, &inside)) {
            blocked_by = inside;
            continue;
          }
          const std::optional<Hit> hit =
              world->Cast(geometry::Ray(sensor, -view), distance + standoff);
          if (hit && hit->object == static_cast<int>(i) && (hit->point - x).norm() < 5e-4) {
            f.reachable = true;
            f.sensor = "range";
            break;
          }
          if (hit) blocked_by = hit->object;
        }
        if (f.reachable) break;
      }
      // The pad, pressed squarely: the tool along the inward normal.
      if (!f.reachable) {
        const double tilt = std::acos(std::clamp(f.normal.z(), -1.0, 1.0));
        double miss = 0;
        bool clear = false;
        for (const Vec3& x : points) {
          const Vec3 flange = x + 0.06 * f.normal;
          if (tilt <= max_tilt && in_reach(flange, &miss) &&
              !world->InsideObject(flange, tool_radius)) {
            clear = true;
            break;
          }
        }
        if (clear) {
          f.reachable = true;
          f.sensor = "tactile";
        }
      }
      if (!f.reachable) {
        if (best_incidence > max_incidence) {
          f.limit = "incidence: the laser meets it at " + Deg(best_incidence) +
                    " at best, over its " + Deg(max_incidence) + " limit by " +
                    Deg(best_incidence - max_incidence) + " (the tool tilts at most " +
                    Deg(max_tilt) + "), and the pad cannot be pressed on it squarely";
        } else if (least_miss < 1e9 && blocked_by == -2) {
          f.limit = "reach: the sensor would be " + Mm(least_miss) +
                    " outside the arm's reach of " + Mm(reach_min) + " to " + Mm(reach_max);
        } else {
          f.limit = std::string("occluded: every beam that could measure it meets ") +
                    (blocked_by == -1 ? "the table"
                     : blocked_by == static_cast<int>(i)
                         ? "the object itself"
                         : "object " + scene.objects[static_cast<size_t>(blocked_by)].id) +
                    " first";
        }
      }
      o.reachable += f.reachable;
      o.faces.push_back(f);
    }
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace aex::drivers::sim
