#include "knowledge_sources/tactile/composite.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "geometry/angles.h"
#include "geometry/polygon.h"

namespace aex::knowledge_sources::tactile {

using geometry::Vec2;
using geometry::Vec3;

drivers::TactileImprint Normalized(drivers::TactileImprint imprint) {
  float top = 0;
  for (float v : imprint.pressure) top = std::max(top, v);
  for (float& v : imprint.pressure) v = top < kNoise ? 0.0f : v / top;
  return imprint;
}

Vec2 Direction(int d) {
  // 0 north (+y), then counter-clockwise: north-west, west, ...
  const double a = M_PI / 2 + d * M_PI / 4;
  return Vec2(std::round(std::cos(a) * 1e9) / 1e9, std::round(std::sin(a) * 1e9) / 1e9);
}

std::vector<int> NextDirections(const drivers::TactileImprint& imprint) {
  const int rows = imprint.rows, cols = imprint.cols;
  const auto on = [&](int r, int c) { return imprint.pressure[r * cols + c] > kContact; };
  bool top = false, bottom = false, left = false, right = false;  // top: the last row (+y)
  for (int c = 0; c < cols; ++c) top |= on(rows - 1, c), bottom |= on(0, c);
  for (int r = 0; r < rows; ++r) right |= on(r, cols - 1), left |= on(r, 0);
  std::vector<int> out;
  // 0 N, 1 NW, 2 W, 3 SW, 4 S, 5 SE, 6 E, 7 NE.
  const bool reach[8] = {top,    top && left,     left,  bottom && left,
                         bottom, bottom && right, right, top && right};
  for (int d = 7; d >= 0; --d) {
    if (reach[d]) out.push_back(d);
  }
  return out;
}

Composite::Composite(const geometry::Box2& region, double pitch_m)
    : origin_(region.min()),
      pitch_(pitch_m),
      rows_(std::max(1, static_cast<int>(std::ceil(region.Size().y() / pitch_m)))),
      cols_(std::max(1, static_cast<int>(std::ceil(region.Size().x() / pitch_m)))),
      value_(static_cast<size_t>(rows_) * cols_, 0.0f),
      sum_(static_cast<size_t>(rows_) * cols_, 0.0),
      seen_(static_cast<size_t>(rows_) * cols_, 0) {}

bool Composite::CellOf(const drivers::TactileImprint& imprint, int r, int c,
                       std::pair<int, int> shift, int* row, int* col) const {
  const Vec3 at = imprint.base_T_pad * Vec3((c - (imprint.cols - 1) / 2.0) * imprint.pitch_m,
                                            (r - (imprint.rows - 1) / 2.0) * imprint.pitch_m, 0);
  *col = static_cast<int>(std::floor((at.x() - origin_.x()) / pitch_)) + shift.first;
  *row = static_cast<int>(std::floor((at.y() - origin_.y()) / pitch_)) + shift.second;
  return *row >= 0 && *col >= 0 && *row < rows_ && *col < cols_;
}

std::pair<int, int> Composite::BestShift(const drivers::TactileImprint& imprint,
                                         int max_shift) const {
  // The least-squared error of the imprint shifted by (dx, dy); infinite without object taxels
  // in the overlap.
  const auto lse = [&](int dx, int dy) {
    double sum_rows = 0;
    int overlap_rows = 0, overlap_cols = 0, object = 0;
    for (int r = 0; r < imprint.rows; ++r) {
      double squared = 0;
      int overlapping = 0;  // t_ov(p): the row's taxels over seen cells
      for (int c = 0; c < imprint.cols; ++c) {
        int row, col;
        if (!CellOf(imprint, r, c, {dx, dy}, &row, &col) || !seen(row, col)) continue;
        ++overlapping;
        const float t = imprint.pressure[r * imprint.cols + c], u = value(row, col);
        squared += (t - u) * (t - u);
        object += (t > kContact || u > kContact) ? 1 : 0;
      }
      if (overlapping == 0) continue;
      ++overlap_rows;
      overlap_cols = std::max(overlap_cols, overlapping);
      sum_rows += squared / overlapping;  // eq. 4.8
    }
    if (object == 0 || overlap_rows == 0) return std::numeric_limits<double>::infinity();
    return sum_rows / (overlap_rows * overlap_cols);  // eq. 4.9
  };
  // The arm puts the pad within a fraction of a taxel, and along a bar the error hardly changes
  // (the reference's caveat: a rectangular overlap's size is ambiguous): a shift must halve the
  // error of none to be taken.
  const double none = lse(0, 0);
  std::pair<int, int> best{0, 0};
  double best_error = none;
  for (int dy = -max_shift; dy <= max_shift; ++dy) {
    for (int dx = -max_shift; dx <= max_shift; ++dx) {
      if (dx == 0 && dy == 0) continue;
      const double e = lse(dx, dy);
      if (e < best_error && e < 0.5 * none) best_error = e, best = {dx, dy};
    }
  }
  return best;
}

void Composite::Add(const drivers::TactileImprint& imprint, std::pair<int, int> shift) {
  const auto reading = [&](int r, int c) { return imprint.pressure[r * imprint.cols + c]; };
  // A taxel that reads nothing amid neighbours in contact is dead, not off the object: it is
  // left out rather than averaged in.
  const auto dead = [&](int r, int c) {
    if (reading(r, c) >= kNoise) return false;
    int on = 0, around = 0;
    for (auto [dr, dc] : {std::pair{-1, 0}, std::pair{1, 0}, std::pair{0, -1}, std::pair{0, 1}}) {
      const int rr = r + dr, cc = c + dc;
      if (rr < 0 || cc < 0 || rr >= imprint.rows || cc >= imprint.cols) continue;
      ++around;
      on += reading(rr, cc) > kContact;
    }
    return on >= 3 || (around < 4 && on == around);
  };
  for (int r = 0; r < imprint.rows; ++r) {
    for (int c = 0; c < imprint.cols; ++c) {
      int row, col;
      if (!CellOf(imprint, r, c, shift, &row, &col) || dead(r, c)) continue;
      const size_t i = static_cast<size_t>(row) * cols_ + col;
      sum_[i] += imprint.pressure[r * imprint.cols + c];
      ++seen_[i];
      value_[i] = static_cast<float>(sum_[i] / seen_[i]);
    }
  }
  ++presses_;
}

std::vector<Vec2> Composite::ContactCells() const {
  std::vector<Vec2> out;
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      if (value(r, c) > kContact) out.push_back(origin_ + pitch_ * Vec2(c + 0.5, r + 0.5));
    }
  }
  return out;
}

std::vector<Vec2> Composite::LargestContact() const {
  std::vector<int> piece(value_.size(), -1);
  std::vector<int> size;
  std::vector<int> queue;
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      const size_t i = static_cast<size_t>(r) * cols_ + c;
      if (piece[i] >= 0 || value(r, c) <= kContact) continue;
      const int id = static_cast<int>(size.size());
      size.push_back(0);
      queue.assign(1, static_cast<int>(i));
      piece[i] = id;
      while (!queue.empty()) {
        const int at = queue.back();
        queue.pop_back();
        ++size[id];
        const int ar = at / cols_, ac = at % cols_;
        for (int dr = -1; dr <= 1; ++dr) {
          for (int dc = -1; dc <= 1; ++dc) {
            const int nr = ar + dr, nc = ac + dc;
            if (nr < 0 || nc < 0 || nr >= rows_ || nc >= cols_) continue;
            const size_t n = static_cast<size_t>(nr) * cols_ + nc;
            if (piece[n] >= 0 || value(nr, nc) <= kContact) continue;
            piece[n] = id;
            queue.push_back(static_cast<int>(n));
          }
        }
      }
    }
  }
  std::vector<Vec2> out;
  if (size.empty()) return out;
  const int largest = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      if (piece[static_cast<size_t>(r) * cols_ + c] == largest)
        out.push_back(origin_ + pitch_ * Vec2(c + 0.5, r + 0.5));
    }
  }
  return out;
}

std::vector<uint8_t> Composite::Grey() const {
  std::vector<uint8_t> out(value_.size());
  for (size_t i = 0; i < value_.size(); ++i) {
    out[i] = seen_[i]
                 ? static_cast<uint8_t>(40 + std::lround(215 * std::clamp(value_[i], 0.0f, 1.0f)))
                 : 0;
  }
  return out;
}

namespace {

// Douglas-Peucker on the open chain points[a..b]: keeps a and b and what lies off their line by
// more than `tolerance`.
void Simplify(const std::vector<Vec2>& points, size_t a, size_t b, double tolerance,
              std::vector<bool>* keep) {
  double worst = 0;
  size_t at = a;
  for (size_t i = a + 1; i < b; ++i) {
    const double d = geometry::SegmentDistance(points[i], points[a], points[b]);
    if (d > worst) worst = d, at = i;
  }
  if (worst <= tolerance) return;
  (*keep)[at] = true;
  Simplify(points, a, at, tolerance, keep);
  Simplify(points, at, b, tolerance, keep);
}

}  // namespace

std::vector<Vec2> Boundary(const Composite& composite) {
  const int rows = composite.rows(), cols = composite.cols();
  const auto in = [&](int r, int c) {
    return r >= 0 && c >= 0 && r < rows && c < cols && composite.value(r, c) > kContact;
  };
  // The sides of contact cells that border no contact, directed with the contact on their left,
  // between corners of the grid (x = column, y = row).
  using Corner = std::pair<int, int>;
  std::multimap<Corner, Corner> edges;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (!in(r, c)) continue;
      if (!in(r - 1, c)) edges.emplace(Corner(c, r), Corner(c + 1, r));
      if (!in(r, c + 1)) edges.emplace(Corner(c + 1, r), Corner(c + 1, r + 1));
      if (!in(r + 1, c)) edges.emplace(Corner(c + 1, r + 1), Corner(c, r + 1));
      if (!in(r, c - 1)) edges.emplace(Corner(c, r + 1), Corner(c, r));
    }
  }
  // Linked into loops; the outer boundary is the one of largest counter-clockwise area (holes
  // run clockwise).
  std::vector<Vec2> best;
  double best_area = 0;
  while (!edges.empty()) {
    std::vector<Corner> loop;
    auto it = edges.begin();
    const Corner start = it->first;
    Corner at = start;
    do {
      loop.push_back(at);
      const Corner next = it->second;
      edges.erase(it);
      at = next;
      it = edges.find(at);
    } while (at != start && it != edges.end());
    // The middles of the cells' sides: a straight edge of the object crosses the staircase of
    // its cells within half a cell of them, where the staircase's corners stand off it by up to
    // a cell.
    std::vector<Vec2> points;
    for (size_t k = 0; k < loop.size(); ++k) {
      const Corner& a = loop[k];
      const Corner& b = loop[(k + 1) % loop.size()];
      points.push_back(composite.origin() +
                       composite.pitch_m() * 0.5 * Vec2(a.first + b.first, a.second + b.second));
    }
    const double area = geometry::Polygon2(points).SignedArea();
    if (area > best_area) best_area = area, best = std::move(points);
  }
  if (best.size() < 4) return best;
  // Corners first: Douglas-Peucker, from the two middles farthest apart, keeps what stands more
  // than 0.75 of a cell off the line between kept ones.
  size_t far = 0;
  for (size_t i = 0; i < best.size(); ++i) {
    if ((best[i] - best[0]).norm() > (best[far] - best[0]).norm()) far = i;
  }
  std::vector<Vec2> chain(best.begin(), best.end());
  chain.push_back(best[0]);
  std::vector<bool> keep(chain.size(), false);
  keep[0] = keep[far] = keep.back() = true;
  const double pitch = composite.pitch_m();
  Simplify(chain, 0, far, 0.75 * pitch, &keep);
  Simplify(chain, far, chain.size() - 1, 0.75 * pitch, &keep);
  std::vector<size_t> corners;
  for (size_t i = 0; i + 1 < chain.size(); ++i) {
    if (keep[i]) corners.push_back(i);
  }
  // Then each side between corners as the line fitted to its middles (total least squares;
  // the middles next to a corner, where the pad rounds it off, left out). A side shorter than
  // 2.5 cells is such a rounded corner, or a stair: it goes, and its neighbours meet (unless
  // they run back along each other: the end of a bar); neighbours within 12 deg of each other
  // are one side.
  struct Side {
    Vec2 point, direction;
    size_t from, to;  // middles best[from..to], cyclically
  };
  const size_t n = best.size();
  const auto fit = [&](size_t from, size_t to) {
    std::vector<Vec2> pts;
    const size_t count = (to + n - from) % n + 1;
    for (size_t k = count > 4 ? 1 : 0; k < (count > 4 ? count - 1 : count); ++k)
      pts.push_back(best[(from + k) % n]);
    const geometry::FittedLine line = geometry::FitLine(pts);
    const Vec2 d =
        line.direction.dot(best[to] - best[from]) < 0 ? Vec2(-line.direction) : line.direction;
    return Side{line.point, d, from, to};
  };
  std::vector<Side> sides;
  for (size_t k = 0; k < corners.size(); ++k)
    sides.push_back(fit(corners[k], corners[(k + 1) % corners.size()]));
  const auto angle = [](const Side& a, const Side& b) {
    return std::acos(std::clamp(a.direction.dot(b.direction), -1.0, 1.0));
  };
  // Where side a's line meets the next side b's (near their shared middle; else that middle).
  const auto meet = [&](const Side& a, const Side& b) {
    const Vec2 shared = 0.5 * (best[a.to] + best[b.from]);
    const double cross = a.direction.x() * b.direction.y() - a.direction.y() * b.direction.x();
    if (std::abs(cross) < 1e-6) return shared;
    const Vec2 w = b.point - a.point;
    const Vec2 x =
        a.point + (w.x() * b.direction.y() - w.y() * b.direction.x()) / cross * a.direction;
    return (x - shared).norm() < 3 * pitch ? x : shared;
  };
  const auto corners_of = [&] {
    std::vector<Vec2> out;
    for (size_t k = 0; k < sides.size(); ++k)
      out.push_back(meet(sides[(k + sides.size() - 1) % sides.size()], sides[k]));
    return out;
  };
  while (sides.size() > 3) {
    bool merged = false;
    for (size_t k = 0; k < sides.size() && !merged; ++k) {
      const size_t next = (k + 1) % sides.size();
      if (angle(sides[k], sides[next]) < geometry::Radians(12)) {
        sides[k] = fit(sides[k].from, sides[next].to);
        sides.erase(sides.begin() + static_cast<long>(next));
        merged = true;
      }
    }
    if (merged) continue;
    // Side k runs from corner k to corner k + 1.
    // (Not a side whose neighbours run back along each other: the end of a bar.)
    const std::vector<Vec2> c = corners_of();
    const size_t m = sides.size();
    const auto run = [&](size_t k) { return (c[(k + 1) % m] - c[k]).norm(); };
    size_t shortest = m;
    for (size_t k = 0; k < m; ++k) {
      const Vec2 a = sides[(k + m - 1) % m].direction, b = sides[(k + 1) % m].direction;
      if (std::abs(a.x() * b.y() - a.y() * b.x()) < 0.5 && a.dot(b) < 0) continue;
      if (shortest == m || run(k) < run(shortest)) shortest = k;
    }
    if (shortest == m || run(shortest) >= 2.5 * pitch) break;
    sides[(shortest + m - 1) % m].to = sides[shortest].from;
    sides[(shortest + 1) % m].from = sides[shortest].to;
    sides.erase(sides.begin() + static_cast<long>(shortest));
  }
  return corners_of();
}

ImprintShape ShapeOf(const Composite& composite) {
  ImprintShape s;
  const std::vector<Vec2> cells = composite.LargestContact();
  if (cells.empty()) return s;
  const double h = composite.pitch_m() / 2;
  s.area_m2 = cells.size() * composite.pitch_m() * composite.pitch_m();
  std::vector<Vec2> corners;
  for (const Vec2& c : cells) {
    for (const Vec2& d : {Vec2(-h, -h), Vec2(h, -h), Vec2(h, h), Vec2(-h, h)})
      corners.push_back(c + d);
  }
  s.outline = Boundary(composite);
  if (s.outline.size() < 3) s.outline = geometry::ConvexHull(corners);
  // The sides of the smallest rectangle around the contact cells' centres, a cell longer each
  // (half a cell beyond the last centre at either end): a bar's length and width, and a T's or
  // an L's as a person would measure them.
  const geometry::Extent extent = geometry::MinAreaExtent(cells);
  s.length_m = extent.length + composite.pitch_m();
  s.width_m = extent.width + composite.pitch_m();
  return s;
}

}  // namespace aex::knowledge_sources::tactile
