#include "knowledge_sources/force/force_normal.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace aex::knowledge_sources::force {

namespace {

// The unknowns of the fit: the x and y scale factors (z's is 1), the friction coefficient and
// the small rotation (a rotation vector) that corrects the mount's calibrated orientation.
using Params = Eigen::Matrix<double, 6, 1>;
using Normal = Eigen::Matrix<double, 6, 6>;

ForceCalibration FromParams(const Params& x) {
  ForceCalibration c;
  c.scale = Vec3(x(0), x(1), 1.0);
  c.friction_mu = x(2);
  c.mount_rotation = x.tail<3>();
  return c;
}

// A wrist's factors are within some per cent of 1, its mount within a degree or two of its
// calibration. Without the factors' prior the fit has a way out that explains any readings:
// friction so high that every push sticks (the reaction along the push) and x and y factors so
// large that the readings' x and y parts vanish. Weighted as an angle error of 5 mrad against a
// factor 20 % off (a mount 2 deg off), they move a fit of good data by less than 0.1 %.
constexpr double kScalePrior = 0.005 / 0.2, kMountPrior = 0.005 / (2 * M_PI / 180);

// Each sample's corrected reading less the statics' reaction (three numbers a sample, about
// the angle between them for small errors), and the priors.
Eigen::VectorXd Residuals(const std::vector<ForceSample>& samples, const Params& x) {
  const ForceCalibration c = FromParams(x);
  const size_t n = 3 * samples.size();
  Eigen::VectorXd r(n + 5);
  for (size_t i = 0; i < samples.size(); ++i) {
    r.segment<3>(3 * i) = CorrectedReaction(samples[i], c) -
                          Reaction(samples[i].normal, samples[i].axis, c.friction_mu);
  }
  r(n) = kScalePrior * (x(0) - 1);
  r(n + 1) = kScalePrior * (x(1) - 1);
  r.tail<3>() = kMountPrior * x.tail<3>();
  return r;
}

// Gauss-Newton from `x` with a numeric Jacobian and step halving.
Params Solve(const std::vector<ForceSample>& samples, Params x, Normal* normal_matrix) {
  Eigen::VectorXd r = Residuals(samples, x);
  Eigen::MatrixXd j(r.size(), 6);
  for (int iteration = 0; iteration < 50; ++iteration) {
    for (int k = 0; k < 6; ++k) {
      Params h = x;
      h(k) += 1e-6;
      j.col(k) = (Residuals(samples, h) - r) / 1e-6;
    }
    const Normal jtj = j.transpose() * j;
    *normal_matrix = jtj;
    const Params step = (jtj + 1e-12 * Normal::Identity()).ldlt().solve(-j.transpose() * r);
    double t = 1;
    bool improved = false;
    for (int halving = 0; halving < 20 && !improved; ++halving, t *= 0.5) {
      Params next = x + t * step;
      next(0) = std::clamp(next(0), 0.5, 2.0);
      next(1) = std::clamp(next(1), 0.5, 2.0);
      next(2) = std::clamp(next(2), 0.0, 1.5);
      const Eigen::VectorXd rn = Residuals(samples, next);
      if (rn.squaredNorm() < r.squaredNorm()) {
        improved = true;
        x = next;
        r = rn;
      }
    }
    if (!improved || (t * step).norm() < 1e-10) break;
  }
  return x;
}

}  // namespace

double AngleBetween(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

Vec3 Reaction(const Vec3& n, const Vec3& axis, double mu) {
  const double c = axis.dot(n);
  const Vec3 along = axis - c * n;
  if (along.norm() < 1e-12) return n;
  const double slide = along.norm() / std::max(1e-12, std::abs(c));
  return (n - std::min(mu, slide) * along.normalized()).normalized();
}

std::optional<Vec3> NormalFromReaction(const Vec3& reaction, const Vec3& axis, double mu,
                                       double min_rad) {
  const Vec3 m = -axis.normalized();
  const Vec3 r = reaction.normalized();
  const double gamma = AngleBetween(r, m);
  if (gamma < min_rad) return std::nullopt;
  const Vec3 u = (r - r.dot(m) * m).normalized();
  const double theta = gamma + std::atan(mu);
  return (std::cos(theta) * m + std::sin(theta) * u).normalized();
}

Vec3 CorrectedReaction(const ForceSample& sample, const ForceCalibration& calibration) {
  const Vec3 local = sample.raw.cwiseQuotient(calibration.scale);
  const Vec3& r = calibration.mount_rotation;
  const Eigen::Quaterniond correction =
      r.norm() < 1e-15 ? Eigen::Quaterniond::Identity()
                       : Eigen::Quaterniond(Eigen::AngleAxisd(r.norm(), r.normalized()));
  return (sample.base_R_sensor * correction * local).normalized();
}

Result<ForceCalibration> Calibrate(const std::vector<ForceSample>& samples, int min_samples) {
  if (static_cast<int>(samples.size()) < min_samples) {
    return FailedPrecondition("calibration needs at least " + std::to_string(min_samples) +
                              " pushes on faces of known normal, got " +
                              std::to_string(samples.size()));
  }
  // The x and y factors show only in readings with sizeable x and y parts.
  double x_part = 0, y_part = 0;
  for (const ForceSample& s : samples) {
    const Vec3 u = s.raw.normalized();
    x_part = std::max(x_part, std::abs(u.x()));
    y_part = std::max(y_part, std::abs(u.y()));
  }
  if (x_part < 0.1 || y_part < 0.1) {
    return FailedPrecondition(
        "the pushes do not tell the scale factors apart: no reading has an x or y part of 10 % "
        "(largest x " +
        std::to_string(x_part) + ", y " + std::to_string(y_part) +
        "); push across the faces, not along their normals");
  }
  Params best = Params::Zero();
  double best_cost = INFINITY;
  Normal best_jtj = Normal::Zero();
  for (double mu : {0.05, 0.2, 0.4, 0.7}) {
    Normal jtj;
    Params start = Params::Zero();
    start.head<3>() = Vec3(1.0, 1.0, mu);
    const Params x = Solve(samples, start, &jtj);
    const double cost = Residuals(samples, x).squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      best = x;
      best_jtj = jtj;
    }
  }
  const Eigen::SelfAdjointEigenSolver<Normal> eig(best_jtj);
  if (!(eig.eigenvalues()(0) > 1e-6 * samples.size())) {
    return FailedPrecondition(
        "the pushes do not tell the friction from the scale factors: every push stuck (inside "
        "the friction cone) or all pushed the same way; push at a larger tilt from the normal");
  }
  ForceCalibration c = FromParams(best);
  c.samples = static_cast<int>(samples.size());
  double sum = 0;
  for (const ForceSample& s : samples) {
    const double a =
        AngleBetween(CorrectedReaction(s, c), Reaction(s.normal, s.axis, c.friction_mu));
    sum += a * a;
    c.worst_rad = std::max(c.worst_rad, a);
  }
  c.residual_rad = std::sqrt(sum / samples.size());
  return c;
}

std::optional<Vec3> ForceNormal(const std::vector<ForceSample>& samples,
                                const ForceCalibration& calibration) {
  Vec3 sum = Vec3::Zero();
  int n = 0;
  // A push that stuck leaves the reaction on its axis: within a degree it tells nothing.
  const double min_rad = M_PI / 180;
  for (const ForceSample& s : samples) {
    std::optional<Vec3> normal = NormalFromReaction(CorrectedReaction(s, calibration), s.axis,
                                                    calibration.friction_mu, min_rad);
    if (!normal) continue;
    sum += *normal;
    ++n;
  }
  if (n == 0 || sum.norm() < 1e-9) return std::nullopt;
  return sum.normalized();
}

double ForceNormalSigma(const ForceCalibration& calibration, int pushes) {
  return std::hypot(calibration.residual_rad / std::sqrt(std::max(1, pushes)), 0.1 * M_PI / 180);
}

Vec3 TiltedPush(const Vec3& n, double tilt_rad, double azimuth_rad) {
  Vec3 up = Vec3::UnitZ() - Vec3::UnitZ().dot(n) * n;
  if (up.norm() < 1e-6) up = Vec3::UnitX() - Vec3::UnitX().dot(n) * n;
  const Vec3 e1 = up.normalized(), e2 = n.cross(e1);
  const Vec3 side = std::cos(azimuth_rad) * e1 + std::sin(azimuth_rad) * e2;
  return (-std::cos(tilt_rad) * n + std::sin(tilt_rad) * side).normalized();
}

}  // namespace aex::knowledge_sources::force
