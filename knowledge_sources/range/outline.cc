#include "knowledge_sources/range/outline.h"

#include <algorithm>
#include <cmath>

#include "geometry/angles.h"
#include "geometry/polygon.h"

namespace aex::knowledge_sources::range {

using geometry::Vec2;
using geometry::Vec3;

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

std::vector<HeightStep> LineSteps(const std::vector<Vec2>& heights, const std::vector<Vec3>& points,
                                  double min_jump_m, double max_gap_m) {
  std::vector<HeightStep> out;
  for (size_t i = 0; i + 1 < heights.size() && i + 1 < points.size(); ++i) {
    if (heights[i + 1].x() - heights[i].x() > max_gap_m) continue;
    const double drop = heights[i].y() - heights[i + 1].y();
    const Vec2 along = (points[i + 1] - points[i]).head<2>();
    if (std::abs(drop) < min_jump_m || along.norm() < 1e-6) continue;
    HeightStep s;
    s.at = 0.5 * (points[i] + points[i + 1]).head<2>();
    s.toward = (drop > 0 ? 1.0 : -1.0) * along.normalized();
    s.high_z = std::max(heights[i].y(), heights[i + 1].y());
    s.low_z = std::min(heights[i].y(), heights[i + 1].y());
    out.push_back(s);
  }
  return out;
}

std::vector<Wall> WallsFromSteps(const std::vector<HeightStep>& steps, int min_steps,
                                 double tolerance_m, double max_spacing_m) {
  const double across = std::sin(geometry::Radians(12));
  std::vector<bool> used(steps.size(), false);
  // The steps on the line through `p` along unit `u` that step down across it, to the side
  // of `n`: the run of them, in order along it with no gap wider than `max_spacing_m`, that
  // holds the point of the line nearest `p`; with the sum of their squared distances from it.
  struct Run {
    std::vector<size_t> steps;
    double squares = 0;
  };
  const auto gather = [&](const Vec2& p, const Vec2& u, const Vec2& n) {
    std::vector<std::pair<double, size_t>> on;
    for (size_t k = 0; k < steps.size(); ++k) {
      const Vec2 q = steps[k].at - p;
      if (!used[k] && std::abs(n.dot(q)) <= tolerance_m && n.dot(steps[k].toward) >= across)
        on.emplace_back(u.dot(q), k);
    }
    std::sort(on.begin(), on.end());
    Run run;
    size_t first = 0;
    for (size_t k = 1; k < on.size() && on[k - 1].first < 0; ++k) {
      if (on[k].first - on[k - 1].first > max_spacing_m) first = k;
    }
    for (size_t k = first; k < on.size(); ++k) {
      if (k > first && on[k].first - on[k - 1].first > max_spacing_m) break;
      run.steps.push_back(on[k].second);
      const double d = n.dot(steps[on[k].second].at - p);
      run.squares += d * d;
    }
    return run;
  };
  // The least-squares line through a run's steps, its normal to their low side.
  const auto fit = [&](const Run& run, Vec2* p, Vec2* u, Vec2* n) {
    std::vector<Vec2> at;
    Vec2 toward = Vec2::Zero();
    for (size_t k : run.steps) at.push_back(steps[k].at), toward += steps[k].toward;
    const geometry::FittedLine line = geometry::FitLine(at);
    *p = line.point;
    *u = line.direction;
    *n = Vec2(u->y(), -u->x());
    if (n->dot(toward) < 0) *n = -*n;
  };
  std::vector<Wall> out;
  while (true) {
    // The line through two steps that gathers the most (the closer to it, the better).
    Run best;
    Vec2 bp, bu, bn;
    for (size_t i = 0; i < steps.size(); ++i) {
      for (size_t j = i + 1; j < steps.size() && !used[i]; ++j) {
        const Vec2 d = steps[j].at - steps[i].at;
        if (used[j] || d.norm() < 0.003 || d.norm() > 0.06) continue;
        const Vec2 u = d.normalized();
        Vec2 n(u.y(), -u.x());
        if (n.dot(steps[i].toward) < 0) n = -n;
        if (n.dot(steps[i].toward) < across || n.dot(steps[j].toward) < across) continue;
        Run run = gather(steps[i].at, u, n);
        if (std::find(run.steps.begin(), run.steps.end(), j) == run.steps.end()) continue;
        if (run.steps.size() > best.steps.size() ||
            (run.steps.size() == best.steps.size() && run.squares < best.squares)) {
          best = std::move(run);
          bp = steps[i].at, bu = u, bn = n;
        }
      }
    }
    if (static_cast<int>(best.steps.size()) < std::max(min_steps, 2)) break;
    // Refined: the steps the least-squares line through the run gathers, while that changes.
    for (int round = 0; round < 3; ++round) {
      Vec2 p, u, n;
      fit(best, &p, &u, &n);
      Run again = gather(p, u, n);
      if (again.steps.size() < best.steps.size() || again.steps == best.steps) break;
      best = std::move(again);
    }
    Wall w;
    Vec2 p, u;
    fit(best, &p, &u, &w.outward);
    double lo = 0, hi = 0;
    for (size_t k = 0; k < best.steps.size(); ++k) {
      const HeightStep& h = steps[best.steps[k]];
      used[best.steps[k]] = true;
      w.top_z += h.high_z / static_cast<double>(best.steps.size());
      w.floor_z += h.low_z / static_cast<double>(best.steps.size());
      const double s = u.dot(h.at - p);
      if (k == 0 || s < lo) lo = s;
      if (k == 0 || s > hi) hi = s;
    }
    w.a = p + lo * u;
    w.b = p + hi * u;
    w.length_m = hi - lo;
    w.steps = static_cast<int>(best.steps.size());
    out.push_back(w);
  }
  return out;
}

}  // namespace aex::knowledge_sources::range
