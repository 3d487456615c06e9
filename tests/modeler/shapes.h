// Exact plane sets of the test solids: the shapes of the reference's Figure 3.5 and the
// eight-faced block of experiment 1 (spec: scenes/experiment-1), all in metres.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "geometry/angles.h"
#include "geometry/plane.h"
#include "modeler/halfspace_modeler.h"

namespace aex::modeler::testing {

using geometry::Plane;

inline Plane P(Vec3 n, double d) { return *Plane::Create(n, d); }
inline Plane Through(const Vec3& point, const Vec3& normal) {
  return *Plane::FromPointNormal(point, normal);
}

// An axis-aligned box [lo, hi].
inline std::vector<Plane> Box(const Vec3& lo, const Vec3& hi) {
  return {P({-1, 0, 0}, -lo.x()), P({1, 0, 0}, hi.x()),   P({0, -1, 0}, -lo.y()),
          P({0, 1, 0}, hi.y()),   P({0, 0, -1}, -lo.z()), P({0, 0, 1}, hi.z())};
}

// A triangular wedge: 0 <= x <= 0.06, 0 <= y <= 0.04, 0 <= z, and a slope from z = 0.03 at
// x = 0 down to z = 0 at x = 0.06.
inline std::vector<Plane> Wedge() {
  return {P({-1, 0, 0}, 0.0), P({0, -1, 0}, 0.0), P({0, 1, 0}, 0.04), P({0, 0, -1}, 0.0),
          Through({0, 0, 0.03}, Vec3(0.03, 0, 0.06).normalized())};
}

// A frustum of a square pyramid: a square base `base` wide, a square top `top` wide, `height`
// high.
inline std::vector<Plane> Frustum(double base = 0.06, double top = 0.03, double height = 0.015) {
  const Vec3 x = Vec3(height, 0, 0.5 * (base - top)).normalized();
  const Vec3 y = Vec3(0, height, 0.5 * (base - top)).normalized();
  const double h = 0.5 * base;
  return {P({0, 0, -1}, 0.0),    P({0, 0, 1}, height),
          Through({h, 0, 0}, x), Through({-h, 0, 0}, {-x.x(), 0, x.z()}),
          Through({0, h, 0}, y), Through({0, -h, 0}, {0, -y.y(), y.z()})};
}

// A square pyramid: four faces through one apex at (0, 0, 0.04).
inline std::vector<Plane> Pyramid() {
  const Vec3 apex(0, 0, 0.04);
  return {P({0, 0, -1}, 0.0), Through(apex, Vec3(0.04, 0, 0.03).normalized()),
          Through(apex, Vec3(-0.04, 0, 0.03).normalized()),
          Through(apex, Vec3(0, 0.04, 0.03).normalized()),
          Through(apex, Vec3(0, -0.04, 0.03).normalized())};
}

// The eight-faced block of experiment 1: a bottom hexagon, a tilted quadrilateral top and
// six sides, no two faces parallel; 8 surfaces, 10 vertices, 16 edges. Built as a frustum
// over a quadrilateral with leaning sides, two of whose bottom corners are cut by planes
// through the top corners above them.
inline std::vector<Plane> Experiment1Block() {
  const std::vector<Vec3> base = {{0, 0, 0}, {0.07, 0, 0}, {0.06, 0.05, 0}, {0, 0.04, 0}};
  const double lean_deg[4] = {4, 7, 10, 13};
  std::vector<Plane> planes = {
      P({0, 0, -1}, 0.0), Through({0.035, 0.025, 0.05}, Vec3(-0.084, 0.024, 0.996).normalized())};
  for (int i = 0; i < 4; ++i) {
    const Vec3 a = base[i], b = base[(i + 1) % 4];
    const Vec3 out = (b - a).cross(Vec3::UnitZ()).normalized();  // outward for a CCW base
    const double t = geometry::Radians(lean_deg[i]);
    planes.push_back(Through(a, std::cos(t) * out + std::sin(t) * Vec3::UnitZ()));
  }
  // The frustum's corners, then the two cuts through the top corners over base[1] and base[3].
  Model frustum = BuildByClipping(ExactPlanes(planes));
  EXPECT_TRUE(frustum.ok()) << frustum.message;
  auto corner = [&](int side_a, int side_b, bool top) {
    // The vertex on the two side planes and on the top (or bottom) plane.
    Vec3 best = Vec3::Zero();
    for (const Vec3& v : frustum.polyhedron.vertices) {
      const bool on = std::abs(planes[2 + side_a].SignedDistance(v)) < 1e-9 &&
                      std::abs(planes[2 + side_b].SignedDistance(v)) < 1e-9 &&
                      std::abs(planes[top ? 1 : 0].SignedDistance(v)) < 1e-9;
      if (on) best = v;
    }
    return best;
  };
  for (int k : {1, 3}) {
    const int before = (k + 3) % 4, after = k;  // sides meeting at corner k
    const Vec3 top = corner(before, after, true);
    const Vec3 bottom = corner(before, after, false);
    const Vec3 prev = corner((before + 3) % 4, before, false);
    const Vec3 next = corner(after, (after + 1) % 4, false);
    const Vec3 p = bottom + 0.35 * (prev - bottom), q = bottom + 0.35 * (next - bottom);
    Vec3 n = (q - top).cross(p - top).normalized();
    if (n.dot(bottom - top) < 0) n = -n;  // outward: toward the corner it cuts off
    planes.push_back(Through(top, n));
  }
  return planes;
}

// A prism over a convex counter-clockwise polygon in the table plane, from z0 to z1.
inline std::vector<Plane> Prism(const std::vector<geometry::Vec2>& polygon, double z0, double z1) {
  std::vector<Plane> planes = {P({0, 0, -1}, -z0), P({0, 0, 1}, z1)};
  for (size_t i = 0; i < polygon.size(); ++i) {
    const geometry::Vec2 a = polygon[i], b = polygon[(i + 1) % polygon.size()];
    const Vec3 out = Vec3(b.y() - a.y(), a.x() - b.x(), 0).normalized();
    planes.push_back(Through(Vec3(a.x(), a.y(), 0), out));
  }
  return planes;
}

// An L of two overlapping boxes: arms 40 and 50 mm long, 20 mm wide, 20 mm high. The convex
// model of its planes is the 20 mm corner cube alone.
inline std::vector<std::vector<Plane>> EllOfTwoBoxes() {
  return {Box({0, 0, 0}, {0.04, 0.02, 0.02}), Box({0, 0, 0}, {0.02, 0.05, 0.02})};
}

// A right-angled wedge on a wider block (Figure 3.5's Wedge ∪ Block): the block is
// 80 x 40 x 20 mm; the wedge stands on its middle, 40 mm long, with a vertical face 30 mm high
// at x = 20 mm sloping down to the block's top at x = 60 mm. 8 surfaces (the block's top is one
// plane in two loops), 14 vertices, 21 edges, 5 parallel pairs.
inline std::vector<std::vector<Plane>> WedgeOnBlock() {
  std::vector<Plane> block = Box({0, 0, 0}, {0.08, 0.04, 0.02});
  std::vector<Plane> wedge = {P({-1, 0, 0}, -0.02), P({0, -1, 0}, 0.0), P({0, 1, 0}, 0.04),
                              P({0, 0, -1}, -0.02),
                              Through({0.02, 0, 0.05}, Vec3(0.03, 0, 0.04).normalized())};
  return {block, wedge};
}

// The outline of experiment 3's concave object: a heptagon with one reflex corner (a step cut
// into one side), 80 mm across; a prism over it 30 mm high has 9 surfaces, 14 vertices and 4
// parallel pairs (the top and bottom, and three of the sides).
inline std::vector<geometry::Vec2> Experiment3Outline() {
  constexpr double deg = geometry::Radians(1);  // radians per degree
  const double lengths[5] = {0.08, 0.05, 0.045, 0.015, 0.02};
  const double headings[7] = {0, 100, 180, 250, 180, 240, 300};
  std::vector<geometry::Vec2> p = {{0, 0}};
  for (int i = 0; i < 5; ++i) {
    p.push_back(p.back() + lengths[i] * geometry::Vec2(std::cos(headings[i] * deg),
                                                       std::sin(headings[i] * deg)));
  }
  // The last two sides close the outline: solve for their lengths.
  const geometry::Vec2 d6(std::cos(headings[5] * deg), std::sin(headings[5] * deg));
  const geometry::Vec2 d7(std::cos(headings[6] * deg), std::sin(headings[6] * deg));
  const geometry::Vec2 gap = -p.back();
  const double det = d6.x() * d7.y() - d6.y() * d7.x();
  const double l6 = (gap.x() * d7.y() - gap.y() * d7.x()) / det;
  p.push_back(p.back() + l6 * d6);
  return p;
}

// Experiment 3's object as two convex prisms: the outline cut along the step's floor line.
inline std::vector<std::vector<Plane>> Experiment3Cells() {
  const auto o = Experiment3Outline();  // o[0..6], reflex corner at o[4]
  // Where the line through o[4] and o[5] meets the side o[1] -> o[2].
  const geometry::Vec2 d = o[2] - o[1];
  const double t = (o[4].y() - o[1].y()) / d.y();
  const geometry::Vec2 q = o[1] + t * d;
  return {Prism({o[0], o[1], q, o[5], o[6]}, 0.0, 0.03), Prism({o[4], q, o[2], o[3]}, 0.0, 0.03)};
}

}  // namespace aex::modeler::testing
