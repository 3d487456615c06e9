// Box2 / Box3: axis-aligned boxes in 2-D (the table plane) and 3-D. A default-constructed box
// is empty (min > max) and becomes the point's box on the first Extend().
//
// Value types; thread-compatible.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <limits>

namespace aex::geometry {

template <int N>
class AxisBox {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;

  AxisBox()
      : min_(Vec::Constant(std::numeric_limits<double>::infinity())),
        max_(Vec::Constant(-std::numeric_limits<double>::infinity())) {}
  // The corners are sorted per axis, so any two opposite corners may be given.
  AxisBox(const Vec& a, const Vec& b) : min_(a.cwiseMin(b)), max_(a.cwiseMax(b)) {}

  const Vec& min() const { return min_; }
  const Vec& max() const { return max_; }
  bool empty() const { return (min_.array() > max_.array()).any(); }

  Vec Center() const { return 0.5 * (min_ + max_); }
  // Edge lengths; zero for an empty box.
  Vec Size() const { return empty() ? Vec(Vec::Zero()) : Vec(max_ - min_); }
  // Area in 2-D, volume in 3-D.
  double Measure() const { return empty() ? 0.0 : (max_ - min_).prod(); }

  void Extend(const Vec& p) {
    min_ = min_.cwiseMin(p);
    max_ = max_.cwiseMax(p);
  }
  void Extend(const AxisBox& other) {
    if (other.empty()) return;
    Extend(other.min_);
    Extend(other.max_);
  }
  // Grows (or, with a negative margin, shrinks) every side by `margin`.
  AxisBox Inflated(double margin) const {
    AxisBox b = *this;
    b.min_.array() -= margin;
    b.max_.array() += margin;
    return b;
  }

  // Inclusive, with a tolerance that widens the box.
  bool Contains(const Vec& p, double tolerance = 0.0) const {
    return ((p.array() >= min_.array() - tolerance) && (p.array() <= max_.array() + tolerance))
        .all();
  }
  bool Intersects(const AxisBox& other) const {
    return !empty() && !other.empty() && (min_.array() <= other.max_.array()).all() &&
           (other.min_.array() <= max_.array()).all();
  }
  // The common part; empty when they do not meet.
  AxisBox Intersection(const AxisBox& other) const {
    AxisBox b;
    b.min_ = min_.cwiseMax(other.min_);
    b.max_ = max_.cwiseMin(other.max_);
    return b;
  }

 private:
  Vec min_;
  Vec max_;
};

using Box2 = AxisBox<2>;
using Box3 = AxisBox<3>;

}  // namespace aex::geometry
