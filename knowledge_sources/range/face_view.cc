#include "knowledge_sources/range/face_view.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "geometry/angles.h"
#include "geometry/polytope.h"

namespace aex::knowledge_sources::range {

using geometry::Vec3;

double Incidence(const Vec3& beam, const Vec3& normal) {
  return std::acos(std::clamp(-beam.normalized().dot(normal.normalized()), -1.0, 1.0));
}

namespace {

// Whether the segment from `x` to `y` passes through the inside of `solid` (by more than 1 mm).
bool Crosses(const Vec3& x, const Vec3& y, const Solid& solid) {
  double t0 = 0, t1 = 1;
  const Vec3 d = y - x;
  for (const geometry::Plane& p : solid) {
    const double a = p.normal().dot(d), b = p.SignedDistance(x) + 0.001;
    if (std::abs(a) < 1e-12) {
      if (b > 0) return false;
      continue;
    }
    const double t = -b / a;  // where the segment crosses the plane grown inward by 1 mm
    if (a > 0)
      t1 = std::min(t1, t);
    else
      t0 = std::max(t0, t);
    if (t0 >= t1) return false;
  }
  return !solid.empty();
}

}  // namespace

double ClearShare(const FaceToView& face, const Vec3& beam, const std::vector<Solid>& solids,
                  double reach_m) {
  std::vector<Vec3> samples = {face.point};
  for (const Vec3& c : face.corners) samples.push_back(c + 0.25 * (face.point - c));
  const Vec3 back = -beam.normalized() * reach_m;
  int clear = 0;
  for (const Vec3& x : samples) {
    // From 2 mm off the face, so that the face's own object (never among `solids`) and the
    // table under an edge do not count.
    const Vec3 from = x - 0.002 * beam.normalized();
    clear += std::none_of(solids.begin(), solids.end(),
                          [&](const Solid& s) { return Crosses(from, x + back, s); });
  }
  return static_cast<double>(clear) / static_cast<double>(samples.size());
}

std::vector<Vec3> CutOfTheModel(const std::vector<geometry::Plane>& planes, double table,
                                const geometry::Plane& cut, const geometry::Box3& around) {
  geometry::ConvexPolytope model = geometry::ConvexPolytope::FromBox(around.Inflated(0.1));
  constexpr double kEps = 1e-6;
  model.Clip(*geometry::Plane::Create(-Vec3::UnitZ(), -table), 0, kEps);
  for (size_t i = 0; i < planes.size(); ++i) model.Clip(planes[i], static_cast<int>(i) + 1, kEps);
  const int id = static_cast<int>(planes.size()) + 1;
  std::vector<Vec3> out;
  if (!model.Clip(cut, id, kEps)) return out;
  for (const geometry::ConvexPolytope::Face& f : model.faces()) {
    if (f.id != id) continue;
    for (int v : f.loop) out.push_back(model.vertices()[v]);
  }
  return out;
}

Vec3 BeamFor(const FaceToView& face, const FaceViewOptions& o, double tilt_rad, double turn_rad,
             std::string* why) {
  const Vec3 n = face.normal.normalized();
  Vec3 view = n;
  const Vec3 horizontal(n.x(), n.y(), 0);
  const double needed = std::acos(std::clamp(n.z(), -1.0, 1.0));
  const double tilt = std::min({tilt_rad, o.max_tilt_rad, needed});
  if ((needed > tilt || turn_rad != 0) && horizontal.norm() > 1e-6) {
    const Vec3 h = Eigen::AngleAxisd(turn_rad, Vec3::UnitZ()) * Vec3(horizontal.normalized());
    view = std::sin(tilt) * h + std::cos(tilt) * Vec3::UnitZ();
  }
  const double incidence = std::acos(std::clamp(view.dot(n), -1.0, 1.0));
  if (incidence > o.max_incidence_rad) {
    char text[220];
    std::snprintf(text, sizeof text,
                  "incidence: the face turns %.0f deg from the vertical; with the beam tilted at "
                  "most %.0f deg it would meet the face at %.0f deg, beyond the %.0f deg the "
                  "laser is used to",
                  geometry::Degrees(needed), geometry::Degrees(std::min(tilt_rad, o.max_tilt_rad)),
                  geometry::Degrees(incidence), geometry::Degrees(o.max_incidence_rad));
    if (why != nullptr) *why = text;
    return Vec3::Zero();
  }
  return -view;
}

std::vector<Vec3> CandidateBeams(const FaceToView& first, const FaceViewOptions& o) {
  std::vector<Vec3> out;
  const auto add = [&](const Vec3& b) {
    if (b.norm() < 0.5 || Incidence(b, first.normal) > o.max_incidence_rad) return;
    for (const Vec3& c : out) {
      if (c.dot(b) > std::cos(geometry::Radians(3))) return;
    }
    out.push_back(b.normalized());
  };
  for (const auto& [tilt, turn] :
       {std::pair{55.0, 0.0}, std::pair{45.0, 0.0}, std::pair{55.0, 30.0}, std::pair{55.0, -30.0},
        std::pair{35.0, 0.0}}) {
    add(BeamFor(first, o, geometry::Radians(tilt), geometry::Radians(turn), nullptr));
  }
  add(-Vec3::UnitZ());
  for (double tilt : {35.0, 55.0}) {
    for (int k = 0; k < 12; ++k) {
      const double a = geometry::Radians(30.0 * k), t = geometry::Radians(tilt);
      add(Vec3(-std::sin(t) * std::cos(a), -std::sin(t) * std::sin(a), -std::cos(t)));
    }
  }
  return out;
}

FaceView PlanView(const std::vector<FaceToView>& faces, const Vec3& beam,
                  const FaceViewOptions& o) {
  FaceView v;
  v.beam = beam.normalized();
  const Vec3 e1 =
      (std::abs(v.beam.z()) < 0.999 ? v.beam.cross(Vec3::UnitZ()) : v.beam.cross(Vec3::UnitX()))
          .normalized();
  const Vec3 e2 = v.beam.cross(e1).normalized();
  const Vec3 origin = faces.empty() ? Vec3(Vec3::Zero()) : faces.front().point;
  double u0 = 1e9, u1 = -1e9, w0 = 1e9, w1 = -1e9, d0 = 1e9, d1 = -1e9;
  for (const FaceToView& f : faces) {
    std::vector<Vec3> corners = f.corners;
    if (corners.empty()) corners.push_back(f.point);
    for (const Vec3& p : corners) {
      const Vec3 q = p - origin;
      u0 = std::min(u0, q.dot(e1)), u1 = std::max(u1, q.dot(e1));
      w0 = std::min(w0, q.dot(e2)), w1 = std::max(w1, q.dot(e2));
      d0 = std::min(d0, q.dot(v.beam)), d1 = std::max(d1, q.dot(v.beam));
    }
  }
  if (faces.empty()) u0 = u1 = w0 = w1 = d0 = d1 = 0;
  u0 -= o.margin_m, u1 += o.margin_m, w0 -= o.margin_m, w1 += o.margin_m;
  const auto cells = [&](double length) {
    const int steps = static_cast<int>(std::ceil(length / o.step_m));
    return std::clamp(steps + 1, 2, o.max_cells);
  };
  v.cols = cells(u1 - u0);
  v.rows = cells(w1 - w0);
  v.along_row = (u1 - u0) * e1;
  v.along_col = (w1 - w0) * e2;
  // Layers: the first reads from `before_m` in front of the nearest corner, each the next
  // stretch of the measuring range (overlapping by 5 mm), until `behind_m` behind the farthest.
  const double span = o.measuring_range_m - 0.005;
  double first = d0 - o.before_m;
  for (int k = 0; k < o.max_layers && first < d1 + o.behind_m; ++k, first += span) {
    v.corners.push_back(origin + u0 * e1 + w0 * e2 + (first - o.standoff_m) * v.beam);
  }
  return v;
}

bool ViewCovers(const Vec3& beam, const Vec3& corner, const Vec3& along_row, const Vec3& along_col,
                const Vec3& x, double inset_m) {
  const Vec3 b = beam.normalized();
  Vec3 q = x - corner;  // seen along the beam onto the window plane
  q -= q.dot(b) * b;
  const double lr = along_row.norm(), lc = along_col.norm();
  if (lr < 1e-9 || lc < 1e-9) return false;
  const double u = q.dot(along_row) / lr, w = q.dot(along_col) / lc;
  return u >= inset_m && u <= lr - inset_m && w >= inset_m && w <= lc - inset_m;
}

std::optional<FootLine> FootOfMissingFace(const std::vector<Vec3>& inside, double azimuth_rad,
                                          const FootOptions& o) {
  std::optional<FootLine> best;
  if (inside.empty()) return best;
  double z = 0;  // the table's height there
  for (const Vec3& x : inside) z += x.z() / static_cast<double>(inside.size());
  const int turns = static_cast<int>(std::floor(geometry::Degrees(o.max_turn_rad)));
  // The straightest first: a tie goes to the smaller turn.
  for (int k = 0; k <= 2 * turns; ++k) {
    const int turn = (k + 1) / 2 * (k % 2 == 1 ? 1 : -1);
    const double psi = azimuth_rad + geometry::Radians(turn);
    const Vec3 out(std::cos(psi), std::sin(psi), 0), along(-std::sin(psi), std::cos(psi), 0);
    double least = 1e9;
    for (const Vec3& x : inside) least = std::min(least, x.dot(out));
    int on = 0;
    double lo = 1e9, hi = -1e9;
    for (const Vec3& x : inside) {
      if (x.dot(out) > least + o.band_m) continue;
      ++on;
      lo = std::min(lo, x.dot(along)), hi = std::max(hi, x.dot(along));
    }
    if (on < o.least_readings || hi - lo < o.least_length_m || (best && on <= best->readings))
      continue;
    FootLine f;
    f.azimuth_rad = std::remainder(psi, 2 * M_PI);
    f.readings = on;
    f.a = least * out + lo * along + Vec3(0, 0, z);
    f.b = least * out + hi * along + Vec3(0, 0, z);
    best = f;
  }
  return best;
}

}  // namespace aex::knowledge_sources::range
