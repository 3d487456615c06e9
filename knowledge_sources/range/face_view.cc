#include "knowledge_sources/range/face_view.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "geometry/angles.h"

namespace aex::knowledge_sources::range {

using geometry::Vec3;

FaceView PlanFaceView(const FaceToView& face, const FaceViewOptions& o, double tilt_rad,
                      double turn_rad) {
  FaceView v;
  const Vec3 n = face.normal.normalized();
  // Where the beam comes from: along the normal, or tilted `tilt_rad` from the vertical toward
  // it when the normal is farther from the vertical than the wrist allows.
  Vec3 view = n;
  const Vec3 horizontal(n.x(), n.y(), 0);
  const double tilt_needed = std::acos(std::clamp(n.z(), -1.0, 1.0));
  const double tilt = std::min(tilt_rad, o.max_tilt_rad);
  if ((tilt_needed > tilt || turn_rad != 0) && horizontal.norm() > 1e-6) {
    const Eigen::AngleAxisd turn(turn_rad, Vec3::UnitZ());
    const Vec3 h = turn * Vec3(horizontal.normalized());
    view = std::sin(std::min(tilt, tilt_needed)) * h +
           std::cos(std::min(tilt, tilt_needed)) * Vec3::UnitZ();
  }
  v.beam = -view;
  v.incidence_rad = std::acos(std::clamp(view.dot(n), -1.0, 1.0));
  if (v.incidence_rad > o.max_incidence_rad) {
    char why[200];
    std::snprintf(why, sizeof why,
                  "incidence: the face turns %.0f deg from the vertical; with the beam tilted at "
                  "most %.0f deg it would meet the face at %.0f deg, beyond the %.0f deg the "
                  "laser reads at",
                  geometry::Degrees(tilt_needed), geometry::Degrees(tilt),
                  geometry::Degrees(v.incidence_rad), geometry::Degrees(o.max_incidence_rad));
    v.why = why;
    return v;
  }
  const Vec3 e1 =
      (std::abs(v.beam.z()) < 0.999 ? v.beam.cross(Vec3::UnitZ()) : v.beam.cross(Vec3::UnitX()))
          .normalized();
  const Vec3 e2 = v.beam.cross(e1).normalized();
  std::vector<Vec3> corners = face.corners;
  if (corners.empty()) corners.push_back(face.point);
  double u0 = 1e9, u1 = -1e9, w0 = 1e9, w1 = -1e9, d0 = 1e9, d1 = -1e9;
  for (const Vec3& p : corners) {
    const Vec3 q = p - face.point;
    u0 = std::min(u0, q.dot(e1)), u1 = std::max(u1, q.dot(e1));
    w0 = std::min(w0, q.dot(e2)), w1 = std::max(w1, q.dot(e2));
    d0 = std::min(d0, q.dot(v.beam)), d1 = std::max(d1, q.dot(v.beam));
  }
  u0 -= o.margin_m, u1 += o.margin_m, w0 -= o.margin_m, w1 += o.margin_m;
  const auto cells = [&](double length) {
    const int n_steps = static_cast<int>(std::ceil(length / o.step_m));
    return std::clamp(n_steps + 1, 2, o.max_cells);
  };
  v.cols = cells(u1 - u0);
  v.rows = cells(w1 - w0);
  v.along_row = (u1 - u0) * e1;
  v.along_col = (w1 - w0) * e2;
  // Layers: the first reads from `before_m` in front of the nearest corner, each the next
  // stretch of the measuring range, until `behind_m` behind the farthest.
  const double span = o.measuring_range_m - 0.005;  // layers overlap a little
  double first = d0 - o.before_m;
  for (int k = 0; k < o.max_layers && first < d1 + o.behind_m; ++k, first += span) {
    v.corners.push_back(face.point + u0 * e1 + w0 * e2 + (first - o.standoff_m) * v.beam);
  }
  v.possible = true;
  return v;
}

bool ViewCovers(const Vec3& beam, const Vec3& corner, const Vec3& along_row, const Vec3& along_col,
                const Vec3& x, double inset_m) {
  const Vec3 b = beam.normalized();
  // The point seen along the beam onto the window plane.
  Vec3 q = x - corner;
  q -= q.dot(b) * b;
  const double lr = along_row.norm(), lc = along_col.norm();
  if (lr < 1e-9 || lc < 1e-9) return false;
  const double u = q.dot(along_row) / lr, w = q.dot(along_col) / lc;
  return u >= inset_m && u <= lr - inset_m && w >= inset_m && w <= lc - inset_m;
}

}  // namespace aex::knowledge_sources::range
