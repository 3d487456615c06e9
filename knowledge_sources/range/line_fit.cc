#include "knowledge_sources/range/line_fit.h"

#include <cmath>

namespace aex::knowledge_sources::range {

namespace {

using geometry::Vec2;

// Total least squares through points [a, b]: the direction (unit) and a point on the line.
struct Line {
  Vec2 point = Vec2::Zero();
  Vec2 dir = Vec2::UnitX();
};

Line Fit(const std::vector<Vec2>& p, int a, int b) {
  Vec2 mean = Vec2::Zero();
  for (int i = a; i <= b; ++i) mean += p[i];
  mean /= (b - a + 1);
  double sxx = 0, sxy = 0, syy = 0;
  for (int i = a; i <= b; ++i) {
    const Vec2 d = p[i] - mean;
    sxx += d.x() * d.x();
    sxy += d.x() * d.y();
    syy += d.y() * d.y();
  }
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  return Line{mean, Vec2(std::cos(angle), std::sin(angle))};
}

double Distance(const Line& l, const Vec2& q) {
  const Vec2 d = q - l.point;
  return std::abs(d.x() * l.dir.y() - d.y() * l.dir.x());
}

double Turn(const Line& a, const Line& b) {
  // Lines have no sense: the angle between directions, folded into [0, pi/2].
  const double c = std::abs(a.dir.dot(b.dir));
  return std::acos(std::min(1.0, c));
}

double Direction(const Line& l) {
  Vec2 d = l.dir;
  if (d.x() < 0) d = -d;  // along the scan
  return std::atan2(d.y(), d.x());
}

}  // namespace

std::vector<ProfileSurface> FitProfile(const std::vector<Vec2>& p, const LineFitOptions& o) {
  struct Run {
    int first, last;
    Line line;
  };
  std::vector<Run> runs;
  // Steps 1-4.
  int start = 0;
  const int n = static_cast<int>(p.size());
  while (start + 1 < n) {
    int end = start + 1;
    Line line = Fit(p, start, end);
    while (end + 1 < n) {
      const Line grown = Fit(p, start, end + 1);
      const bool turned = end - start >= 2 && Turn(line, grown) > o.turn_threshold_rad;
      const bool far = end - start >= 2 && Distance(line, p[end + 1]) > o.residual_threshold_m;
      if (turned || far) break;
      line = grown;
      ++end;
    }
    runs.push_back({start, end, line});
    start = end + 1;
  }
  // Step 5: drop lines of too few points.
  std::vector<Run> kept;
  for (const Run& r : runs) {
    if (r.last - r.first + 1 >= o.min_points) kept.push_back(r);
  }
  // Step 6: successive short lines turning a little each time make one curved surface.
  std::vector<ProfileSurface> out;
  for (size_t i = 0; i < kept.size();) {
    size_t j = i;
    const auto is_short = [&](const Run& r) { return r.last - r.first + 1 <= o.short_line_points; };
    while (j + 1 < kept.size() && is_short(kept[j]) && is_short(kept[j + 1]) &&
           Turn(kept[j].line, kept[j + 1].line) < o.curve_turn_rad) {
      ++j;
    }
    ProfileSurface s;
    s.first = kept[i].first;
    s.last = kept[j].last;
    s.lines = static_cast<int>(j - i + 1);
    s.type = s.lines >= 3 ? "curved" : "planar";
    if (s.type == "planar" && s.lines > 1) {  // two short lines: not a curve, each its own face
      j = i;
      s.last = kept[i].last;
      s.lines = 1;
    }
    if (s.type == "curved") {
      const Vec2 chord = p[s.last] - p[s.first];
      s.angle_rad = std::atan2(chord.y(), chord.x());
    } else {
      s.angle_rad = Direction(kept[i].line);
    }
    out.push_back(s);
    i = j + 1;
  }
  return out;
}

}  // namespace aex::knowledge_sources::range
