#include "drivers/sim/touch.h"

#include <algorithm>
#include <cmath>

namespace aex::drivers::sim {

namespace {
constexpr double kTaxelStiffness = 400.0;  // N/m per taxel spring (a 10 x 16 pad: 64 kN/m)
constexpr double kRigidStiffness = 2e5;
}  // namespace

SimTactilePad::SimTactilePad(World* world, SimArm* arm, const Profiles& p)
    : world_(world),
      arm_(arm),
      rows_(static_cast<int>(p.sensor("tactile", "rows"))),
      cols_(static_cast<int>(p.sensor("tactile", "cols"))),
      pitch_(p.sensor("tactile", "pitch_m")),
      full_scale_(p.sensor("tactile", "full_scale_depth_m")),
      noise_(p.sensor("tactile", "noise")),
      crosstalk_(p.sensor("tactile", "crosstalk")),
      press_time_(p.sensor("tactile", "press_time_s")),
      faults_(world->scene(), "tactile"),
      rng_(world->Stream("tactile")) {
  // Dead taxels: the profile's fraction and any injected fault, chosen once.
  const double fraction = std::max(p.sensor("tactile", "dead_fraction"), faults_.dead_fraction());
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < rows_ * cols_; ++i) dead_.push_back(u(rng_) < fraction);
}

Result<TactileImprint> SimTactilePad::Press(const Pose& flange_pose, double force_n) {
  AEX_RETURN_IF_ERROR(faults_.Use(rng_));
  if (!(force_n > 0)) return InvalidArgument("a press needs a positive force");
  Result<Motion> m = arm_->MoveTo(flange_pose, 0);
  if (!m.ok()) return m.status();
  const Pose pad = m->reached * arm_->TrueMount("tactile");
  const Vec3 normal = pad.Rotate(Vec3::UnitZ());
  // How far each taxel travels before it meets a surface, and how stiff that surface is.
  const int n = rows_ * cols_;
  std::vector<double> gap(n, 1e9), stiffness(n, kTaxelStiffness);
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      const Vec3 at =
          pad * Vec3((c - (cols_ - 1) / 2.0) * pitch_, (r - (rows_ - 1) / 2.0) * pitch_, 0);
      auto hit = world_->Cast(geometry::Ray(at, normal), 0.05);
      if (!hit) continue;
      const int i = r * cols_ + c;
      gap[i] = hit->t;
      const double k_surface = hit->object >= 0 && world_->scene().objects[hit->object].compliant
                                   ? world_->scene().objects[hit->object].stiffness_n_per_m / n
                                   : kRigidStiffness;
      stiffness[i] = 1.0 / (1.0 / kTaxelStiffness + 1.0 / k_surface);  // springs in series
    }
  }
  TactileImprint imprint;
  imprint.rows = rows_;
  imprint.cols = cols_;
  imprint.pitch_m = pitch_;
  imprint.full_scale_m = full_scale_;
  imprint.base_T_pad = pad;
  imprint.pressure.assign(n, 0.0f);
  const double first = *std::min_element(gap.begin(), gap.end());
  arm_->AddTime(press_time_);
  if (first > 0.05) return imprint;  // nothing under the pad: an empty imprint
  imprint.first_contact_m = first;
  // Lower the pad until the springs carry the force (bisection on the travel).
  auto force_at = [&](double s) {
    double f = 0;
    for (int i = 0; i < n; ++i) f += stiffness[i] * std::max(0.0, s - gap[i]);
    return f;
  };
  double lo = first, hi = first + 0.05;
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (force_at(mid) < force_n ? lo : hi) = mid;
  }
  const double s = 0.5 * (lo + hi);
  imprint.force_n = force_at(s);
  imprint.travel_m = s - first;
  std::vector<double> p(n);
  for (int i = 0; i < n; ++i) {
    // The taxel's own compression: its share of the series springs.
    const double squeeze = std::max(0.0, s - gap[i]) * stiffness[i] / kTaxelStiffness;
    p[i] = std::min(1.0, squeeze / full_scale_);
  }
  std::normal_distribution<double> noise(0.0, noise_);
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      const int i = r * cols_ + c;
      double around = 0;
      int count = 0;
      for (auto [dr, dc] : {std::pair{-1, 0}, std::pair{1, 0}, std::pair{0, -1}, std::pair{0, 1}}) {
        const int rr = r + dr, cc = c + dc;
        if (rr < 0 || cc < 0 || rr >= rows_ || cc >= cols_) continue;
        around += p[rr * cols_ + cc];
        ++count;
      }
      double v = (1 - crosstalk_) * p[i] + crosstalk_ * (count ? around / count : 0) + noise(rng_);
      if (dead_[i]) v = 0;
      imprint.pressure[i] = static_cast<float>(std::clamp(v, 0.0, 1.0));
    }
  }
  return imprint;
}

SimForceTorque::SimForceTorque(const World* world, const SimArm* arm, const Profiles& p)
    : world_(world),
      arm_(arm),
      scale_(p.sensor("force", "scale_x"), p.sensor("force", "scale_y"),
             p.sensor("force", "scale_z")),
      noise_n_(p.sensor("force", "noise_n")),
      noise_nm_(p.sensor("force", "noise_nm")),
      mu_(p.sensor("force", "friction_mu")),
      faults_(world->scene(), "force"),
      rng_(world->Stream("force")) {}

Vec3 SimForceTorque::TrueForce() const {
  // The tool tip at the flange point, pushing along the tool axis.
  const Pose flange = arm_->CurrentPose();
  const Vec3 axis = flange.Rotate(Vec3::UnitZ());
  const Vec3 tip = flange.translation();
  auto hit = world_->Cast(geometry::Ray(tip - 0.05 * axis, axis), 0.1);
  if (!hit || hit->t >= 0.05) return Vec3::Zero();
  const double depth = (0.05 - hit->t) * std::abs(axis.dot(hit->normal));
  double k = kRigidStiffness;
  if (hit->object >= 0 && world_->scene().objects[hit->object].compliant) {
    k = world_->scene().objects[hit->object].stiffness_n_per_m;
  }
  const double normal_force = k * depth;
  // The tool's push has a part along the surface; it slides, and friction opposes the slide.
  const Vec3 along = axis - axis.dot(hit->normal) * hit->normal;
  Vec3 friction = Vec3::Zero();
  if (along.norm() > 1e-9) {
    const double slide = along.norm() / std::max(1e-9, std::abs(axis.dot(hit->normal)));
    friction = -along.normalized() * std::min(mu_, slide) * normal_force;
  }
  return normal_force * hit->normal + friction;
}

Result<Wrench> SimForceTorque::Read() {
  AEX_RETURN_IF_ERROR(faults_.Use(rng_));
  const Pose flange = arm_->CurrentPose();
  const Pose sensor = flange * arm_->TrueMount("force");
  const Vec3 f_world = TrueForce();
  const Vec3 f_local = sensor.rotation().conjugate() * f_world;
  std::normal_distribution<double> n(0.0, noise_n_), t(0.0, noise_nm_);
  // The contact is at the tool tip (the flange point): its lever arm about the sensor.
  const Vec3 lever = flange.translation() - sensor.translation();
  const Vec3 tau_local = sensor.rotation().conjugate() * lever.cross(f_world);
  Wrench w;
  w.force_n = scale_.cwiseProduct(f_local) + Vec3(n(rng_), n(rng_), n(rng_));
  w.torque_nm = tau_local + Vec3(t(rng_), t(rng_), t(rng_));
  return w;
}

}  // namespace aex::drivers::sim
