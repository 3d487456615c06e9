#include "knowledge_sources/range/outline.h"

#include <algorithm>
#include <cmath>

#include "geometry/angles.h"
#include "geometry/polygon.h"

namespace aex::knowledge_sources::range {

using geometry::Vec2;

std::vector<OutlineSide> OutlineSides(const std::vector<Vec2>& hull, double min_length_m,
                                      double max_turn_deg) {
  std::vector<OutlineSide> out;
  const size_t n = hull.size();
  if (n < 3) return out;
  const auto dir = [&](size_t i) { return Vec2((hull[(i + 1) % n] - hull[i]).normalized()); };
  const auto turn = [&](size_t i) {  // at vertex i+1, from edge i to edge i+1, degrees
    const Vec2 u = dir(i), v = dir((i + 1) % n);
    return geometry::Degrees(std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v)));
  };
  // Start the runs at the sharpest corner, so that no run wraps around the start.
  size_t start = 0;
  for (size_t i = 0; i < n; ++i) {
    if (turn(i) > turn(start)) start = i;
  }
  start = (start + 1) % n;
  // An edge joins the run when it keeps within `max_turn_deg` of the run's direction so far
  // (its edges summed, so long edges weigh more); an edge shorter than 3 mm has no direction
  // to speak of and always joins.
  const double cos_limit = std::cos(geometry::Radians(max_turn_deg));
  std::vector<std::vector<size_t>> runs = {{start}};
  Vec2 heading = hull[(start + 1) % n] - hull[start];
  for (size_t k = 1; k < n; ++k) {
    const size_t i = (start + k) % n;
    const Vec2 edge = hull[(i + 1) % n] - hull[i];
    if (edge.norm() < 0.003 || edge.normalized().dot(heading.normalized()) >= cos_limit) {
      runs.back().push_back(i);
      heading += edge;
    } else {
      runs.push_back({i});
      heading = edge;
    }
  }
  for (const std::vector<size_t>& run : runs) {
    // The run's vertices, from its first edge's start to its last edge's end.
    std::vector<Vec2> v;
    for (size_t i : run) v.push_back(hull[i]);
    v.push_back(hull[(run.back() + 1) % n]);
    double length = 0;
    for (size_t i = 0; i + 1 < v.size(); ++i) length += (v[i + 1] - v[i]).norm();
    if (length < min_length_m) continue;
    // The direction of least squares through the vertices, turned the run's way.
    const geometry::FittedLine line = geometry::FitLine(v);
    const Vec2 c = line.point;
    Vec2 d = line.direction;
    if (d.dot(v.back() - v.front()) < 0) d = -d;
    OutlineSide s;
    // The ends: the first and last vertices brought onto the fitted line.
    s.a = c + d * d.dot(v.front() - c);
    s.b = c + d * d.dot(v.back() - c);
    s.direction = d;
    s.outward = Vec2(d.y(), -d.x());  // counter-clockwise outline: the right-hand side is out
    s.length_m = (s.b - s.a).norm();
    out.push_back(s);
  }
  return out;
}

}  // namespace aex::knowledge_sources::range
