#include "knowledge_sources/tactile/composite.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

std::vector<uint8_t> Composite::Grey() const {
  std::vector<uint8_t> out(value_.size());
  for (size_t i = 0; i < value_.size(); ++i) {
    out[i] = seen_[i]
                 ? static_cast<uint8_t>(40 + std::lround(215 * std::clamp(value_[i], 0.0f, 1.0f)))
                 : 0;
  }
  return out;
}

ImprintShape ShapeOf(const Composite& composite) {
  ImprintShape s;
  const std::vector<Vec2> cells = composite.ContactCells();
  if (cells.empty()) return s;
  const double h = composite.pitch_m() / 2;
  s.area_m2 = cells.size() * composite.pitch_m() * composite.pitch_m();
  std::vector<Vec2> corners;
  for (const Vec2& c : cells) {
    for (const Vec2& d : {Vec2(-h, -h), Vec2(h, -h), Vec2(h, h), Vec2(-h, h)})
      corners.push_back(c + d);
  }
  s.outline = geometry::ConvexHull(corners);
  // The sides of the smallest rectangle around the contact cells' centres, a cell longer each
  // (half a cell beyond the last centre at either end): a bar's length and width, and a T's or
  // an L's as a person would measure them.
  const geometry::Extent extent = geometry::MinAreaExtent(cells);
  s.length_m = extent.length + composite.pitch_m();
  s.width_m = extent.width + composite.pitch_m();
  return s;
}

}  // namespace aex::knowledge_sources::tactile
