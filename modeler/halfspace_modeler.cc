#include "modeler/halfspace_modeler.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "geometry/angles.h"
#include "geometry/polytope.h"
#include "geometry/union_boundary.h"

namespace aex::modeler {

namespace {

using geometry::Box3;
using geometry::ConvexPolytope;
using geometry::Plane;

constexpr const char* kBoxSideNames[6] = {"-x", "+x", "-y", "+y", "-z", "+z"};

std::string Mm(double metres) {
  std::ostringstream s;
  s.precision(3);
  s << metres * 1000.0 << " mm";
  return s.str();
}

Model Fail(ModelStatus status, std::string message, std::vector<int> planes = {}) {
  Model m;
  m.status = status;
  m.message = std::move(message);
  m.planes = std::move(planes);
  return m;
}

// Checks the input; on success fills `out` with the planes.
// Inside a bounding box one plane is enough (the box closes the rest); without, four.
std::optional<Model> CheckInput(std::span<const SensedPlane> in, bool bounded,
                                std::vector<Plane>* out) {
  if (bounded && in.empty()) {
    return Fail(ModelStatus::kInsufficient,
                "a solid inside a bounding box needs at least one plane, got 0");
  }
  if (!bounded && in.size() < 4) {
    return Fail(ModelStatus::kInsufficient,
                "a solid needs four or more planes, got " + std::to_string(in.size()));
  }
  for (size_t i = 0; i < in.size(); ++i) {
    const SensedPlane& p = in[i];
    const int id = static_cast<int>(i);
    if (!p.normal.allFinite() || !std::isfinite(p.offset) || !std::isfinite(p.sigma_normal_rad) ||
        !std::isfinite(p.sigma_offset_m) || p.sigma_normal_rad < 0 || p.sigma_offset_m < 0) {
      return Fail(ModelStatus::kInvalid,
                  "plane " + std::to_string(i) + " is not finite (or has a negative sigma)", {id});
    }
    const double length = p.normal.norm();
    if (std::abs(length - 1.0) > 1e-6) {
      return Fail(ModelStatus::kInvalid,
                  "plane " + std::to_string(i) + " has a normal of length " +
                      std::to_string(length) + "; expected a unit normal",
                  {id});
    }
    out->push_back(*Plane::Create(p.normal, p.offset));
  }
  return std::nullopt;
}

double Scale(std::span<const Plane> planes, const ModelOptions& options) {
  double s = 0.0;
  for (const Plane& p : planes) s = std::max(s, std::abs(p.offset()));
  if (options.bounds) s = std::max(s, options.bounds->max().cwiseAbs().maxCoeff());
  return s + 1.0;
}

// Decides which vertices are too close to tell apart, from the planes' uncertainty.
//
// A vertex fixed by planes n_i . x = d_i has covariance (sum n_i n_i^T / s_i^2)^-1, where s_i
// is how far plane i may be off at that vertex: its offset sigma and its tilt sigma times the
// distance from the vertex to the centre of the face (a sensor measures a face about its
// middle, so the tilt pivots there). Two vertices merge when they are closer than
// merge_sigmas standard deviations of their difference, along the line that joins them, or
// closer than min_merge_m.
class Resolution {
 public:
  Resolution(std::span<const SensedPlane> in, std::vector<Vec3> centres, const ModelOptions& o)
      : in_(in), centres_(std::move(centres)), options_(o) {}

  template <typename Planes>
  Eigen::Matrix3d Covariance(const Vec3& x, const Planes& planes) const {
    Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
    for (int i : planes) {
      if (i < 0 || static_cast<size_t>(i) >= in_.size()) continue;  // a box face: exact
      const SensedPlane& p = in_[i];
      const double r = (x - centres_[i]).norm();
      const double var =
          p.sigma_offset_m * p.sigma_offset_m + p.sigma_normal_rad * p.sigma_normal_rad * r * r;
      if (var <= 0) return Eigen::Matrix3d::Zero();  // an exact plane pins it
      info += p.normal * p.normal.transpose() / var;
    }
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(info, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Vec3 w = svd.singularValues();
    if (w(0) <= 0) return Eigen::Matrix3d::Zero();
    // The pseudo-inverse: directions no sensed plane constrains (a box face's) get no variance.
    const double largest = w(0);
    for (int k = 0; k < 3; ++k) w(k) = w(k) > 1e-12 * largest ? 1.0 / w(k) : 0.0;
    return svd.matrixV() * w.asDiagonal() * svd.matrixU().transpose();
  }

  // True when the two vertices cannot be told apart.
  bool Indistinct(const Vec3& a, const Eigen::Matrix3d& ca, const Vec3& b,
                  const Eigen::Matrix3d& cb) {
    const Vec3 d = b - a;
    const double length = d.norm();
    if (length <= options_.min_merge_m) return true;
    const Vec3 u = d / length;
    const double limit = options_.merge_sigmas * std::sqrt(std::max(0.0, u.dot((ca + cb) * u)));
    largest_ = std::max(largest_, std::min(limit, length));
    return length <= limit;
  }
  // The largest distance at which two vertices were found indistinct so far (at least the
  // minimum).
  double largest() const { return std::max(largest_, options_.min_merge_m); }

 private:
  std::span<const SensedPlane> in_;
  std::vector<Vec3> centres_;
  const ModelOptions& options_;
  double largest_ = 0;
};

// Names the planes that leave no room: the near-opposite pair with the largest overlap
// deficit, or, failing one, the plane whose half-space emptied the solid.
Model Contradiction(std::span<const Plane> planes, int emptied_by) {
  int best_i = -1, best_j = -1;
  double worst = 0.0;
  for (size_t i = 0; i < planes.size(); ++i) {
    for (size_t j = i + 1; j < planes.size(); ++j) {
      if (planes[i].normal().dot(planes[j].normal()) > -std::cos(geometry::Radians(2.0))) continue;
      const double gap = planes[i].offset() + planes[j].offset();  // room between them
      if (gap < worst) worst = gap, best_i = static_cast<int>(i), best_j = static_cast<int>(j);
    }
  }
  if (best_i >= 0) {
    return Fail(ModelStatus::kEmpty,
                "planes " + std::to_string(best_i) + " and " + std::to_string(best_j) +
                    " contradict each other: they face opposite ways and overlap by " + Mm(-worst) +
                    ", leaving no room for a solid between them",
                {best_i, best_j});
  }
  return Fail(ModelStatus::kEmpty,
              "the half-spaces have no common interior: plane " + std::to_string(emptied_by) +
                  " cuts away everything the planes before it left",
              {emptied_by});
}

// Orders the vertices of a convex face counter-clockwise about its outward normal.
void OrderLoop(const std::vector<Vec3>& vertices, const Vec3& normal, std::vector<int>* loop) {
  Vec3 c = Vec3::Zero();
  for (int v : *loop) c += vertices[v];
  c /= static_cast<double>(loop->size());
  const Vec3 u =
      (std::abs(normal.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(normal).normalized();
  const Vec3 w = normal.cross(u);
  std::sort(loop->begin(), loop->end(), [&](int a, int b) {
    const Vec3 ra = vertices[a] - c, rb = vertices[b] - c;
    return std::atan2(ra.dot(w), ra.dot(u)) < std::atan2(rb.dot(w), rb.dot(u));
  });
}

void FillRedundant(Model* m, size_t input_count) {
  std::vector<char> used(input_count, 0);
  for (const PolyFace& f : m->polyhedron.faces) {
    if (f.plane >= 0 && static_cast<size_t>(f.plane) < input_count) used[f.plane] = 1;
  }
  for (size_t i = 0; i < input_count; ++i) {
    if (!used[i]) m->redundant_planes.push_back(static_cast<int>(i));
  }
}

}  // namespace

const char* Name(ModelStatus status) {
  switch (status) {
    case ModelStatus::kOk:
      return "ok";
    case ModelStatus::kInsufficient:
      return "insufficient";
    case ModelStatus::kInvalid:
      return "invalid";
    case ModelStatus::kUnbounded:
      return "unbounded";
    case ModelStatus::kEmpty:
      return "empty";
  }
  return "?";
}

std::vector<SensedPlane> ExactPlanes(std::span<const Plane> planes) {
  std::vector<SensedPlane> out;
  for (const Plane& p : planes) out.push_back({p.normal(), p.offset(), 0.0, 0.0});
  return out;
}

Model BuildByClipping(std::span<const SensedPlane> in, const ModelOptions& options) {
  std::vector<Plane> planes;
  if (auto bad = CheckInput(in, options.bounds.has_value(), &planes)) return *bad;
  const double scale = Scale(planes, options);
  const double eps = 1e-10 * scale;
  const Box3 start = options.bounds
                         ? options.bounds->Inflated(options.bounds_margin_m)
                         : Box3(Vec3::Constant(-100.0 * scale), Vec3::Constant(100.0 * scale));
  ConvexPolytope solid = ConvexPolytope::FromBox(start);
  for (size_t i = 0; i < planes.size(); ++i) {
    solid.Clip(planes[i], static_cast<int>(i), eps);
    if (solid.empty()) return Contradiction(planes, static_cast<int>(i));
  }
  solid.Compact();
  std::vector<int> box_faces;
  for (const auto& f : solid.faces()) {
    if (f.id < 0) box_faces.push_back(f.id);
  }
  std::sort(box_faces.rbegin(), box_faces.rend());
  if (!box_faces.empty() && !options.bounds) {
    std::string open;
    for (int id : box_faces) open += std::string(open.empty() ? "" : ", ") + kBoxSideNames[-1 - id];
    return Fail(ModelStatus::kUnbounded, "the planes leave the solid open toward " + open +
                                             "; sense a surface there or give a bounding box");
  }
  // Merge the vertices that the planes' uncertainty cannot tell apart.
  std::vector<Vec3> centres(planes.size(), Vec3::Zero());
  std::vector<geometry::SmallIntList> incident(solid.vertices().size());
  for (const auto& f : solid.faces()) {
    for (int v : f.loop) incident[v].push_back(f.id);
    if (f.id < 0) continue;
    for (int v : f.loop) centres[f.id] += solid.vertices()[v] / static_cast<double>(f.loop.size());
  }
  Resolution resolution(in, centres, options);
  std::vector<Eigen::Matrix3d> covariance;
  for (size_t v = 0; v < solid.vertices().size(); ++v) {
    covariance.push_back(resolution.Covariance(solid.vertices()[v], incident[v]));
  }
  solid.CollapseEdges([&](int a, int b) {
    return resolution.Indistinct(solid.vertices()[a], covariance[a], solid.vertices()[b],
                                 covariance[b]);
  });
  if (solid.empty()) return Contradiction(planes, static_cast<int>(planes.size()) - 1);

  Model m;
  m.merge_distance_m = resolution.largest();
  m.box_faces = box_faces;
  Polyhedron& p = m.polyhedron;
  p.vertices = solid.vertices();
  p.planes = planes;
  const int n = static_cast<int>(planes.size());
  for (int side = 0; side < 6 && !box_faces.empty(); ++side) {
    p.planes.push_back(ConvexPolytope::FromBox(start).faces()[side].plane);
  }
  for (const auto& f : solid.faces()) {
    const int plane = f.id >= 0 ? f.id : n + (-1 - f.id);
    p.faces.push_back(PolyFace{plane, f.loop, false});
  }
  FillRedundant(&m, planes.size());
  return m;
}

Model BuildUnion(std::span<const std::vector<SensedPlane>> cells, const ModelOptions& options) {
  if (cells.empty()) return Fail(ModelStatus::kInsufficient, "a union needs at least one cell");
  std::vector<ConvexPolytope> solids;
  double largest_merge = 0;
  for (size_t c = 0; c < cells.size(); ++c) {
    Model cell = BuildByClipping(cells[c], options);
    if (!cell.ok()) {
      cell.message = "cell " + std::to_string(c) + ": " + cell.message;
      return cell;
    }
    largest_merge = std::max(largest_merge, cell.merge_distance_m);
    // The cell again as a polytope, from its (merged) faces.
    ConvexPolytope solid = ConvexPolytope::FromBox(cell.polyhedron.Bounds().Inflated(1.0));
    for (int q : cell.polyhedron.SurfacePlanes()) {
      solid.Clip(cell.polyhedron.planes[q], q, 1e-12);
    }
    solid.Compact();
    solids.push_back(std::move(solid));
  }
  Result<geometry::Polyhedron> boundary =
      geometry::UnionBoundary(solids, std::max(options.min_merge_m, 1e-9));
  if (!boundary.ok()) return Fail(ModelStatus::kInvalid, boundary.status().message());
  Model m;
  m.merge_distance_m = largest_merge;
  m.polyhedron = std::move(boundary).value();
  return m;
}

Model BuildByTripleIntersection(std::span<const SensedPlane> in, const ModelOptions& options) {
  std::vector<Plane> planes;
  if (auto bad = CheckInput(in, options.bounds.has_value(), &planes)) return *bad;
  const int n = static_cast<int>(planes.size());
  const double scale = Scale(planes, options);
  const double eps = 1e-10 * scale;
  const bool has_box = options.bounds.has_value();
  const Box3 box = has_box ? options.bounds->Inflated(options.bounds_margin_m) : Box3();

  struct Candidate {
    Vec3 x;
    std::array<int, 3> planes;
  };
  std::vector<Candidate> found;
  bool any_regular = false;
  Eigen::Matrix3d s;
  Vec3 d;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      for (int k = j + 1; k < n; ++k) {
        s.row(0) = planes[i].normal().transpose();
        s.row(1) = planes[j].normal().transpose();
        s.row(2) = planes[k].normal().transpose();
        d << planes[i].offset(), planes[j].offset(), planes[k].offset();
        // S = U W V^T: singular when the smallest singular value is (close to) zero.
        Eigen::JacobiSVD<Eigen::Matrix3d> svd(s, Eigen::ComputeFullU | Eigen::ComputeFullV);
        const Vec3 w = svd.singularValues();
        if (w(2) <= 1e-9 * w(0)) continue;
        any_regular = true;
        const Vec3 x = svd.solve(d);
        bool inside = true;
        for (int q = 0; q < n && inside; ++q) {
          if (q != i && q != j && q != k) inside = planes[q].SignedDistance(x) <= eps;
        }
        if (inside && has_box) inside = box.Contains(x);
        if (inside) found.push_back({x, {i, j, k}});
      }
    }
  }
  if (!any_regular) {
    return Fail(ModelStatus::kUnbounded,
                "no three of the planes meet in a single point (they are all parallel to one "
                "direction), so they cannot close a solid");
  }
  if (found.empty()) return Contradiction(planes, n - 1);

  // Cluster the candidates that the planes' uncertainty cannot tell apart.
  std::vector<Vec3> centres(n, Vec3::Zero());
  std::vector<int> on_count(n, 0);
  for (const Candidate& c : found) {
    for (int q : c.planes) centres[q] += c.x, ++on_count[q];
  }
  for (int q = 0; q < n; ++q) {
    if (on_count[q] > 0) centres[q] /= on_count[q];
  }
  Resolution resolution(in, centres, options);
  std::vector<Eigen::Matrix3d> covariance;
  for (const Candidate& c : found) {
    covariance.push_back(resolution.Covariance(c.x, c.planes));
  }
  std::vector<int> root(found.size());
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](int v) {
    while (root[v] != v) v = root[v] = root[root[v]];
    return v;
  };
  for (size_t a = 0; a < found.size(); ++a) {
    for (size_t b = a + 1; b < found.size(); ++b) {
      if (resolution.Indistinct(found[a].x, covariance[a], found[b].x, covariance[b])) {
        root[find(static_cast<int>(a))] = find(static_cast<int>(b));
      }
    }
  }
  Model m;
  m.merge_distance_m = resolution.largest();
  Polyhedron& p = m.polyhedron;
  p.planes = planes;
  std::vector<int> index(found.size(), -1);
  std::vector<std::vector<int>> on_plane(n);
  std::vector<Vec3> sum;
  std::vector<int> count;
  std::vector<std::vector<char>> incident;
  for (size_t a = 0; a < found.size(); ++a) {
    const int r = find(static_cast<int>(a));
    if (index[r] < 0) {
      index[r] = static_cast<int>(sum.size());
      sum.push_back(Vec3::Zero());
      count.push_back(0);
      incident.emplace_back(n, 0);
    }
    const int v = index[r];
    sum[v] += found[a].x;
    ++count[v];
    for (int q : found[a].planes) incident[v][q] = 1;
  }
  for (size_t v = 0; v < sum.size(); ++v) {
    p.vertices.push_back(sum[v] / count[v]);
    for (int q = 0; q < n; ++q) {
      if (incident[v][q]) on_plane[q].push_back(static_cast<int>(v));
    }
  }
  for (int q = 0; q < n; ++q) {
    if (on_plane[q].size() < 3) continue;
    std::vector<int> loop = on_plane[q];
    OrderLoop(p.vertices, planes[q].normal(), &loop);
    p.faces.push_back(PolyFace{q, std::move(loop), false});
  }
  if (!p.IsClosed()) {
    if (options.bounds) {
      m.status = ModelStatus::kUnbounded;
      m.message =
          "the vertices inside the bounding box do not close a solid; some surface has "
          "not been sensed";
    } else {
      return Fail(ModelStatus::kUnbounded,
                  "the planes do not close a solid; sense the missing surfaces or give a "
                  "bounding box");
    }
  }
  FillRedundant(&m, planes.size());
  return m;
}

}  // namespace aex::modeler
