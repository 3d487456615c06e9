#include "modeler/fusion.h"

#include <algorithm>
#include <cmath>

namespace aex::modeler {

namespace {

// Inverse-variance weights; an exact estimate (sigma 0) dominates.
double Weight(double sigma) { return 1.0 / std::max(sigma * sigma, 1e-18); }

SensedPlane Combine(std::span<const SensedPlane> all, const std::vector<int>& members) {
  Vec3 n = Vec3::Zero();
  double wn = 0, d = 0, wd = 0;
  for (int i : members) {
    const SensedPlane& p = all[i];
    const double a = Weight(p.sigma_normal_rad), b = Weight(p.sigma_offset_m);
    n += a * p.normal;
    wn += a;
    d += b * p.offset;
    wd += b;
  }
  SensedPlane out;
  out.normal = n.normalized();
  out.offset = d / wd;
  out.sigma_normal_rad = std::sqrt(1.0 / wn);
  out.sigma_offset_m = std::sqrt(1.0 / wd);
  if (out.sigma_normal_rad < 1e-9) out.sigma_normal_rad = 0;
  if (out.sigma_offset_m < 1e-9) out.sigma_offset_m = 0;
  return out;
}

}  // namespace

bool SameSurface(const SensedPlane& a, const SensedPlane& b, const FusionOptions& o) {
  const double cos_angle = std::clamp(a.normal.dot(b.normal), -1.0, 1.0);
  const double angle = std::acos(cos_angle);
  const double angle_gate =
      std::max(o.min_angle_rad, o.gate_sigmas * std::hypot(a.sigma_normal_rad, b.sigma_normal_rad));
  const double offset_gate =
      std::max(o.min_offset_m, o.gate_sigmas * std::hypot(a.sigma_offset_m, b.sigma_offset_m));
  const Vec3& r = o.reference_point;
  const double shift = (a.offset - a.normal.dot(r)) - (b.offset - b.normal.dot(r));
  return angle <= angle_gate && std::abs(shift) <= offset_gate;
}

std::vector<FusedPlane> FusePlanes(std::span<const SensedPlane> estimates,
                                   const FusionOptions& options) {
  std::vector<FusedPlane> groups;
  for (size_t i = 0; i < estimates.size(); ++i) {
    bool joined = false;
    for (FusedPlane& g : groups) {
      if (SameSurface(g.plane, estimates[i], options)) {
        g.members.push_back(static_cast<int>(i));
        g.plane = Combine(estimates, g.members);
        joined = true;
        break;
      }
    }
    if (!joined) groups.push_back({estimates[i], {static_cast<int>(i)}});
  }
  return groups;
}

}  // namespace aex::modeler
