#include "knowledge_sources/tactile/tracking.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "geometry/angles.h"
#include "geometry/polygon.h"

namespace aex::knowledge_sources::tactile {

namespace {

using geometry::Vec2;

// A line with a direction: the face lies on its left.
struct Line {
  Vec2 point = Vec2::Zero(), along = Vec2::UnitX();
  Vec2 outward() const { return {along.y(), -along.x()}; }
  double Distance(const Vec2& p) const { return outward().dot(p - point); }  // + outward
  Vec2 Foot(const Vec2& p) const { return p - Distance(p) * outward(); }
  EdgeLine Edge() const { return {outward(), outward().dot(point), 0, 0}; }
  static Line Of(const EdgeLine& e) {
    return {e.offset * e.normal, Vec2(-e.normal.y(), e.normal.x())};
  }
};

// The least-squares line through `points`, running the way `along` does.
Line Fit(const std::vector<Vec2>& points, const Vec2& along) {
  const geometry::FittedLine f = geometry::FitLine(points);
  return {f.point, f.direction.dot(along) < 0 ? Vec2(-f.direction) : f.direction};
}

double TurnDeg(const Vec2& from, const Vec2& to) {
  return geometry::Degrees(std::atan2(from.x() * to.y() - from.y() * to.x(), from.dot(to)));
}

std::string Mm(double m) {
  std::ostringstream s;
  s.precision(2);
  s << std::fixed << m * 1000 << " mm";
  return s.str();
}

// An edge being tracked: its points so far, its line through them, and the vertex it began at.
struct Tracked {
  std::vector<Vec2> points;
  Line line;
  std::optional<Vec2> start;
  void Add(const std::vector<Vec2>& more) {
    points.insert(points.end(), more.begin(), more.end());
    if (points.size() >= 2) line = Fit(points, line.along);
  }
  EdgeLine Final() const {
    EdgeLine e = line.Edge();
    e.points = static_cast<int>(points.size());
    double sq = 0;
    for (const Vec2& p : points) sq += line.Distance(p) * line.Distance(p);
    e.rms_m = points.empty() ? 0 : std::sqrt(sq / points.size());
    return e;
  }
};

// The boundary points `keep(point, outward step)` holds for.
template <typename Keep>
BoundaryPoints Where(const BoundaryPoints& b, Keep keep) {
  BoundaryPoints out;
  for (size_t i = 0; i < b.points.size(); ++i) {
    if (!keep(b.points[i], b.outward[i])) continue;
    out.points.push_back(b.points[i]);
    out.outward.push_back(b.outward[i]);
  }
  return out;
}

// A step out of contact across `line` (within 78 deg of its outward normal): both kinds of step
// on the staircase of an edge 20 deg off the pad's rows, not those of an edge that meets it.
bool Across(const Vec2& step, const Line& line) {
  return step.normalized().dot(line.outward()) > 0.2;
}

// Within `band` of `line` and stepping out of contact across it.
bool OnLine(const Vec2& p, const Vec2& step, const Line& line, double band) {
  return std::abs(line.Distance(p)) < band && Across(step, line);
}

// The points of `b` on `line` (OnLine).
std::vector<Vec2> Near(const BoundaryPoints& b, const Line& line, double band) {
  return Where(b,
               [&](const Vec2& p, const Vec2& outward) { return OnLine(p, outward, line, band); })
      .points;
}

struct Corner {
  Vec2 vertex;
  Line next;
  std::vector<Vec2> points;  // the next edge's, in this imprint
  double turn_deg = 0;       // + left (a convex corner), - right (a reflex one)
};

// A vertex ahead of the edge: among the points `others` (not this edge's), a line turned at
// least 20 deg from it that meets it more than three taxels past where it began, not behind
// the pad's last place (`from`) and not more than three taxels past the farthest of the edge's
// points (`reach`, along it: past a reflex corner the line runs on with no edge on it), its
// points running on from the vertex. The three strongest lines are tried in turn; a line within
// 20 deg of parallel (the far side of a narrow face) is not one.
std::optional<Corner> CornerAhead(const Tracked& edge, const Vec2& from, double reach,
                                  BoundaryPoints others, double pitch) {
  for (int attempt = 0; attempt < 3; ++attempt) {
    const std::optional<EdgeLine> e = StrongestEdge(others, pitch);
    if (!e) return std::nullopt;
    const Line next = Line::Of(*e);
    std::vector<Vec2> on = Near(others, next, 1.5 * pitch);
    const double turn = TurnDeg(edge.line.along, next.along);
    const std::optional<Vec2> v = Meet(edge.line.Edge(), *e);
    bool ok = v && std::abs(turn) >= 20 && (*v - from).dot(edge.line.along) > -pitch &&
              (!edge.start || (*v - *edge.start).dot(edge.line.along) > 3 * pitch) &&
              v->dot(edge.line.along) < reach + 3 * pitch;
    if (ok) {
      double run = 0;  // the points' mean distance on from the vertex along the next edge
      for (const Vec2& p : on) run += (p - *v).dot(next.along) / on.size();
      ok = run > 0;
    }
    if (ok) {
      Corner c{*v, next, {}, turn};
      for (const Vec2& p : on) {
        if ((p - *v).dot(next.along) > -pitch) c.points.push_back(p);
      }
      return c;
    }
    // Not a vertex: try the next strongest line without these points.
    others = Where(others, [&](const Vec2& p, const Vec2&) {
      return std::abs(next.Distance(p)) >= 1.5 * pitch;
    });
  }
  return std::nullopt;
}

}  // namespace

Result<TrackedFace> TrackEdges(const EdgeLine& first, const Vec2& seen_at, double pitch,
                               const PressOnFace& press, const TrackOptions& options) {
  TrackedFace out;
  const double band = 1.5 * pitch;
  // The pad runs 20 deg off the edge, its leading end turned over the face. Along the edge, an
  // edge would fall between the same two rows from end to end, known to half a taxel; at 6 deg
  // its staircase steps once over the pad's length, and the line through it still turns by the
  // step; at 20 deg it steps every three taxels, six times over the pad, and the steps average
  // out. Over the face, the leading end sees an edge meeting this one ahead across most of the
  // pad's width.
  // The pad centred at `at_centre`, on the edge.
  const auto Press = [&](const Vec2& at_centre, const Vec2& along, double skew_deg = 20) {
    ++out.presses;
    return press(at_centre, Eigen::Rotation2Dd(geometry::Radians(skew_deg)) * along);
  };
  Tracked edge;
  edge.line = Line::Of(first);
  edge.line.point = edge.line.Foot(seen_at);
  Vec2 at = edge.line.point;

  // Align: the pad along the edge, centred on it; pressed again while the edge it shows lies
  // off the pad's centre line or turned from its axis.
  for (int k = 0;; ++k) {
    Result<BoundaryPoints> b = Press(edge.line.Foot(at), edge.line.along);
    if (!b.ok()) return b.status();
    // The strongest line among the points stepping out of contact the way the probe's edge did.
    const std::optional<EdgeLine> e = StrongestEdge(
        Where(*b, [&](const Vec2&,
                      const Vec2& outward) { return outward.dot(edge.line.outward()) > 0; }),
        pitch);
    if (!e || e->normal.dot(edge.line.outward()) < std::cos(geometry::Radians(25))) {
      out.events.push_back("aligning: no edge under the pad where the probe saw one");
      return out;
    }
    Line seen = Line::Of(*e);
    seen.point = seen.Foot(at);
    const double drift = std::abs(seen.Distance(edge.line.Foot(at)));
    const double turn = std::abs(TurnDeg(edge.line.along, seen.along));
    edge.line = seen;
    if ((drift > band || turn > 4) && k < 2 && out.presses < options.max_presses) {
      ++out.recentred;
      out.events.push_back(
          "re-centred: the edge lay " + Mm(drift) + " off the pad's centre line, " +
          std::to_string(static_cast<int>(std::lround(turn))) + " deg off its axis");
      at = seen.point;
      continue;
    }
    edge.Add(Near(*b, seen, band));
    break;
  }

  std::vector<Tracked> done;
  double step = options.step_m;
  int lost = 0;
  while (out.presses < options.max_presses) {
    const Vec2 next = edge.line.Foot(at) + step * edge.line.along;
    Result<BoundaryPoints> b = Press(edge.line.Foot(next), edge.line.along);
    if (!b.ok()) return b.status();
    // Past the vertex this edge began at: its points (on its line) and the others.
    const BoundaryPoints past = Where(*b, [&](const Vec2& p, const Vec2&) {
      return !edge.start || (p - *edge.start).dot(edge.line.along) >= pitch;
    });
    const BoundaryPoints mine = Where(past, [&](const Vec2& p, const Vec2& outward) {
      return OnLine(p, outward, edge.line, band);
    });
    const BoundaryPoints others = Where(past, [&](const Vec2& p, const Vec2& outward) {
      return !OnLine(p, outward, edge.line, band);
    });
    double reach = -1e9;  // the farthest of the edge's points along it
    for (const Vec2& p : edge.points) reach = std::max(reach, p.dot(edge.line.along));
    for (const Vec2& p : mine.points) reach = std::max(reach, p.dot(edge.line.along));
    std::optional<Corner> corner = CornerAhead(edge, at, reach, others, pitch);
    // The edge ends inside the pad and nothing seen turns off it (a reflex corner: the next
    // edge runs out across the pad's outer part; an edge too short to show): the pad turned
    // across the edge at its end shows where the next one goes.
    const double far_end = edge.line.Foot(next).dot(edge.line.along) + 7 * pitch;
    if (!corner && mine.points.size() >= 4 && reach < far_end - 3 * pitch &&
        out.presses < options.max_presses) {
      const Vec2 end = edge.line.Foot(reach * edge.line.along);
      out.events.push_back("the edge ends inside the pad: the pad turned across it");
      Result<BoundaryPoints> look = Press(end, -edge.line.outward());
      if (!look.ok()) return look.status();
      const BoundaryPoints across = Where(*look, [&](const Vec2& p, const Vec2&) {
        return std::abs(edge.line.Distance(p)) >= band || (p - end).dot(edge.line.along) >= pitch;
      });  // not this edge's
      corner = CornerAhead(edge, at, reach, across, pitch);
    }
    if (corner) {
      lost = 0;
      step = options.step_m;
      std::vector<Vec2> before;  // this edge's points up to the vertex
      for (const Vec2& p : mine.points) {
        if ((p - corner->vertex).dot(edge.line.along) < 0) before.push_back(p);
      }
      edge.Add(before);
      const Vec2 vertex = Meet(edge.line.Edge(), corner->next.Edge()).value_or(corner->vertex);
      std::ostringstream s;
      s.precision(3);
      s << "a vertex at (" << vertex.x() * 1000 << ", " << vertex.y() * 1000 << ") mm, turning "
        << std::lround(corner->turn_deg) << " deg";
      out.events.push_back(s.str());
      done.push_back(edge);
      // Round again: the vertex on the first edge's line, the next edge running along it.
      const Line& head = done.front().line;
      if (done.size() > 1 && corner->next.along.dot(head.along) > std::cos(geometry::Radians(20)) &&
          std::abs(head.Distance(vertex)) < 0.003) {
        done.front().Add(corner->points);
        out.closed = true;
        out.events.push_back("closed: back on the first edge");
        break;
      }
      if (static_cast<int>(done.size()) >= options.max_edges) {
        out.events.push_back("stopped: " + std::to_string(done.size()) +
                             " edges, the most tracked");
        break;
      }
      edge = Tracked{};
      edge.line = corner->next;
      edge.line.point = edge.line.Foot(vertex);
      edge.start = vertex;
      edge.Add(corner->points);
      at = edge.line.Foot(vertex);
      continue;
    }
    if (mine.points.size() < 4) {
      // Contact lost, or no edge where the line runs: half a step back, at most twice in a row.
      if (++lost > 2) {
        out.events.push_back("lost the edge " + Mm(step * 4) + " past the last imprint");
        break;
      }
      ++out.retried;
      out.events.push_back("no edge under the pad " + Mm(step) + " on: half a step back");
      step *= 0.5;
      continue;
    }
    lost = 0;
    step = options.step_m;
    // The edge drifting across the pad: re-centred, and pressed again there.
    const Line here = Fit(mine.points, edge.line.along);
    const double drift = std::abs(here.Distance(edge.line.Foot(next)));
    edge.Add(mine.points);
    at = next;
    if (drift > band && out.presses < options.max_presses) {
      ++out.recentred;
      out.events.push_back("re-centred: the edge drifted " + Mm(drift) +
                           " off the pad's centre line");
      Result<BoundaryPoints> again = Press(edge.line.Foot(next), edge.line.along);
      if (!again.ok()) return again.status();
      edge.Add(Where(*again, [&](const Vec2& p, const Vec2& outward) {
                 return OnLine(p, outward, edge.line, band) &&
                        (!edge.start || (p - *edge.start).dot(edge.line.along) >= pitch);
               }).points);
    }
  }
  if (!out.closed) done.push_back(edge);
  // An edge shorter than the pad is seen by a press or two only, its staircase always the same
  // way: one more press at its middle with the pad turned the other way (-20 deg) halves what
  // the taxels leave of its direction.
  const size_t m = done.size();
  for (size_t k = 0; out.closed && m >= 3 && k < m && out.presses < options.max_presses; ++k) {
    const std::optional<Vec2> from = Meet(done[(k + m - 1) % m].line.Edge(), done[k].line.Edge());
    const std::optional<Vec2> to = Meet(done[k].line.Edge(), done[(k + 1) % m].line.Edge());
    if (!from || !to || (*to - *from).norm() > 0.045) continue;
    const Line& line = done[k].line;
    Result<BoundaryPoints> b = Press(line.Foot(0.5 * (*from + *to)), line.along, -20);
    if (!b.ok()) return b.status();
    std::vector<Vec2> more;
    for (const Vec2& p : Near(*b, line, band)) {
      const double t = (p - *from).dot(line.along);
      if (t > pitch && t < (*to - *from).norm() - pitch) more.push_back(p);
    }
    done[k].Add(more);
  }
  for (const Tracked& t : done) out.polygon.edges.push_back(t.Final());
  const size_t n = out.polygon.edges.size();
  for (size_t i = 0; i < n; ++i) {
    out.polygon.vertices.push_back(
        n < 2 || (!out.closed && i + 1 == n)
            ? std::nullopt
            : Meet(out.polygon.edges[i], out.polygon.edges[(i + 1) % n]));
  }
  return out;
}

}  // namespace aex::knowledge_sources::tactile
