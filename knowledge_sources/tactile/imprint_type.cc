#include "knowledge_sources/tactile/imprint_type.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "geometry/polygon.h"
#include "knowledge_sources/tactile/composite.h"

namespace aex::knowledge_sources::tactile {

namespace {

using geometry::Vec2;
using Line = ImprintType::Line;

// A reading is touched above this; readings of a flat face lie within kPlaneRms of a plane
// (their noise and cross-talk at the contact's boundary; a curved face is some tenths off).
constexpr float kTouched = 0.15f;
constexpr double kPlaneRms = 0.06;

// The line through most of `points` (within `tolerance`), refined by least squares on them:
// every pair of points is tried (a boundary has some tens). `inliers` gets their indices.
Line BestLine(const std::vector<Vec2>& points, double tolerance, std::vector<size_t>* inliers) {
  Line best;
  inliers->clear();
  for (size_t i = 0; i < points.size(); ++i) {
    for (size_t j = i + 1; j < points.size(); ++j) {
      const Vec2 d = points[j] - points[i];
      if (d.norm() < 1e-12) continue;
      const Vec2 n(-d.y() / d.norm(), d.x() / d.norm());
      std::vector<size_t> in;
      for (size_t k = 0; k < points.size(); ++k) {
        if (std::abs(n.dot(points[k] - points[i])) <= tolerance) in.push_back(k);
      }
      if (in.size() > inliers->size()) {
        *inliers = in;
        best.point = points[i];
        best.direction = d.normalized();
      }
    }
  }
  if (inliers->size() < 2) return best;
  // Least squares: the principal axis of the inliers.
  std::vector<Vec2> on;
  for (size_t k : *inliers) on.push_back(points[k]);
  const geometry::FittedLine line = geometry::FitLine(on);
  best.point = line.point;
  best.direction = line.direction;
  best.points = static_cast<int>(inliers->size());
  return best;
}

// The points of `points` not in `used`.
std::vector<Vec2> Rest(const std::vector<Vec2>& points, const std::vector<size_t>& used) {
  std::vector<Vec2> out;
  for (size_t k = 0; k < points.size(); ++k) {
    if (std::find(used.begin(), used.end(), k) == used.end()) out.push_back(points[k]);
  }
  return out;
}

}  // namespace

ImprintType ClassifyImprint(const drivers::TactileImprint& raw) {
  const drivers::TactileImprint im = Normalized(raw);
  const int rows = im.rows, cols = im.cols;
  const double pitch = im.pitch_m > 0 ? im.pitch_m : 1.0;
  ImprintType out;
  if (static_cast<int>(im.pressure.size()) != rows * cols || rows < 2 || cols < 2) {
    out.kind = "none";
    out.why = "the imprint has no taxels";
    return out;
  }
  const auto at = [&](int r, int c) { return im.pressure[r * cols + c]; };
  const auto centre = [&](double r, double c) {
    return Vec2((c - (cols - 1) / 2.0) * pitch, (r - (rows - 1) / 2.0) * pitch);
  };
  int contact = 0;
  for (float v : im.pressure) contact += v > kContact;
  if (contact == 0) {
    out.kind = "none";
    out.why = "nothing under the pad";
    return out;
  }
  // A flat face presses the taxels by a plane's heights (a level pad alike, a tilted one in a
  // ramp); a curved one on a line or a spot, the readings falling away from it as no plane
  // does. The readings neither saturated nor untouched are fitted with a plane.
  Eigen::MatrixXd a(0, 3);
  Eigen::VectorXd b(0);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const float v = raw.pressure[r * cols + c];
      if (v <= kTouched * 0.5f || v >= 0.97f) continue;
      const Vec2 x = centre(r, c) / pitch;
      a.conservativeResize(a.rows() + 1, 3);
      b.conservativeResize(b.rows() + 1);
      a.row(a.rows() - 1) << 1, x.x(), x.y();
      b(b.rows() - 1) = v;
    }
  }
  double rms = 0;
  if (a.rows() >= 6) {
    const Eigen::Vector3d fit = a.colPivHouseholderQr().solve(b);
    rms = std::sqrt((a * fit - b).squaredNorm() / a.rows());
  }
  out.flat_readings = rms <= kPlaneRms;
  if (contact >= 0.97 * rows * cols && out.flat_readings) {
    out.kind = "flat";
    out.why = "contact under the whole pad";
    return out;
  }
  if (!out.flat_readings) {
    out.kind = "curved";
    out.why = "the readings lie on no plane: " + std::to_string(rms) + " rms off the best of " +
              std::to_string(a.rows()) + " taxels";
    return out;
  }
  // The boundary: midway between a taxel in contact and a neighbour that is not.
  std::vector<Vec2> boundary;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (at(r, c) <= kContact) continue;
      if (c + 1 < cols && at(r, c + 1) <= kContact) boundary.push_back(centre(r, c + 0.5));
      if (c > 0 && at(r, c - 1) <= kContact) boundary.push_back(centre(r, c - 0.5));
      if (r + 1 < rows && at(r + 1, c) <= kContact) boundary.push_back(centre(r + 0.5, c));
      if (r > 0 && at(r - 1, c) <= kContact) boundary.push_back(centre(r - 0.5, c));
    }
  }
  // A line must explain its points to within the staircase a slanted edge leaves on the grid,
  // and what is left over after one or two lines is noise (a tenth of the boundary, or two).
  const double tolerance = 0.6 * pitch;
  const size_t spare = std::max<size_t>(2, boundary.size() / 10);
  std::vector<size_t> first_in;
  const Line first = BestLine(boundary, tolerance, &first_in);
  if (first.points < 4) {
    out.kind = "curved";
    out.why = "the contact's boundary is no straight line";
    return out;
  }
  out.lines.push_back(first);
  const std::vector<Vec2> rest = Rest(boundary, first_in);
  if (rest.size() <= spare) {
    out.kind = "edge";
    out.why = "one straight boundary through " + std::to_string(first.points) + " points";
    return out;
  }
  std::vector<size_t> second_in;
  const Line second = BestLine(rest, tolerance, &second_in);
  const double angle =
      std::acos(std::clamp(std::abs(first.direction.dot(second.direction)), 0.0, 1.0)) * 180 / M_PI;
  if (second.points >= 3 && Rest(rest, second_in).size() <= spare && angle >= 20) {
    out.kind = "corner";
    out.lines.push_back(second);
    out.angle_deg = angle;
    out.why = "two straight boundaries meeting at " + std::to_string(angle) + " deg";
    return out;
  }
  out.lines.clear();
  out.kind = "curved";
  out.why = "the contact's boundary is no one or two straight lines (" +
            std::to_string(boundary.size()) + " points)";
  return out;
}

}  // namespace aex::knowledge_sources::tactile
