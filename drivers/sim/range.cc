#include "drivers/sim/range.h"

#include <cmath>
#include <sstream>

#include "geometry/angles.h"

namespace aex::drivers::sim {

SimRange::SimRange(const World* world, SimArm* arm, const Profiles& p)
    : world_(world),
      arm_(arm),
      standoff_(p.sensor("range", "standoff_m")),
      range_(p.sensor("range", "measuring_range_m")),
      noise_(p.sensor("range", "noise_m")),
      bias_(p.sensor("range", "bias_m")),
      quantum_(p.sensor("range", "quantisation_m")),
      max_incidence_rad_(geometry::Radians(p.sensor("range", "max_incidence_deg"))),
      dropout_(p.sensor("range", "dropout")),
      edge_zone_(p.sensor("range", "edge_zone_m")),
      sample_time_(p.sensor("range", "sample_time_s")),
      faults_(world->scene(), "range"),
      rng_(world->Stream("range")) {}

RangeReading SimRange::Read(const Pose& flange_pose) {
  RangeReading r;
  const Pose truth = flange_pose * arm_->TrueMount("range");
  r.base_T_sensor = flange_pose * *arm_->Mount("range");  // as calibrated
  arm_->AddTime(sample_time_);
  std::uniform_real_distribution<double> u(0, 1);
  const geometry::Ray beam(truth.translation(), truth.Rotate(Vec3::UnitZ()));
  const std::optional<Hit> hit = world_->Cast(beam, standoff_ + range_ + 0.05);
  std::ostringstream why;
  why.precision(3);
  if (!hit || hit->t > standoff_ + range_) {
    why << "out of range: no return within " << (standoff_ + range_) * 1000 << " mm";
  } else if (hit->t < standoff_) {
    r.too_close = true;
    why << "too close: the surface is " << hit->t * 1000 << " mm away, inside the "
        << standoff_ * 1000 << " mm standoff";
  } else {
    const double incidence = std::acos(std::clamp(-hit->normal.dot(beam.direction()), -1.0, 1.0));
    if (incidence > max_incidence_rad_) {
      why << "grazing incidence: " << geometry::Degrees(incidence)
          << " deg from the normal, beyond " << geometry::Degrees(max_incidence_rad_) << " deg";
    } else if (hit->edge_distance_m < edge_zone_ && u(rng_) < 0.5) {
      why << "dropout at an edge";
      r.transient = true;
    } else if (u(rng_) < dropout_ / std::max(0.05, std::cos(incidence)) || faults_.Dropout(rng_)) {
      // Dropouts grow as the incidence steepens (less light comes back).
      why << "dropout";
      r.transient = true;
    } else {
      // Steeper incidence spreads the spot: more noise.
      const double sigma = noise_ / std::max(0.2, std::cos(incidence));
      double range = hit->t + bias_ + std::normal_distribution<double>(0.0, sigma)(rng_);
      if (quantum_ > 0) range = std::round(range / quantum_) * quantum_;
      r.valid = true;
      r.range_m = range;
      r.point = r.base_T_sensor * Vec3(0, 0, range);
      return r;
    }
  }
  r.invalid_reason = why.str();
  return r;
}

Result<RangeReading> SimRange::Point(const Pose& flange_pose) {
  AEX_RETURN_IF_ERROR(faults_.Use(rng_));
  Result<Motion> m = arm_->MoveTo(flange_pose, 0);
  if (!m.ok()) return m.status();
  return Read(m->reached);
}

Result<std::vector<RangeReading>> SimRange::Line(const Pose& from, const Pose& to, int samples) {
  if (samples < 2) return InvalidArgument("a line scan needs two or more samples");
  AEX_RETURN_IF_ERROR(faults_.Use(rng_));
  Result<Motion> m = arm_->MoveTo(from, 0);
  if (!m.ok()) return m.status();
  std::string why;
  if (!arm_->Reachable(to, &why)) return FailedPrecondition(why);
  std::vector<RangeReading> out;
  for (int i = 0; i < samples; ++i) {
    const double t = static_cast<double>(i) / (samples - 1);
    const Pose at(from.rotation().slerp(t, to.rotation()),
                  from.translation() + t * (to.translation() - from.translation()));
    out.push_back(Read(at));
  }
  Result<Motion> end = arm_->MoveTo(to, 0);
  if (!end.ok()) return end.status();
  return out;
}

Result<std::vector<RangeReading>> SimRange::Grid(const Pose& corner, const Vec3& along_row,
                                                 const Vec3& along_col, int rows, int cols) {
  if (rows < 1 || cols < 1) return InvalidArgument("a grid needs at least one row and column");
  AEX_RETURN_IF_ERROR(faults_.Use(rng_));
  // The sweep starts at the corner (an aborted arm refuses it).
  Result<Motion> start = arm_->MoveTo(corner, 0);
  if (!start.ok()) return start.status();
  std::vector<RangeReading> out;
  out.reserve(static_cast<size_t>(rows) * cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Vec3 offset =
          (cols > 1 ? along_row * (static_cast<double>(c) / (cols - 1)) : Vec3(Vec3::Zero())) +
          (rows > 1 ? along_col * (static_cast<double>(r) / (rows - 1)) : Vec3(Vec3::Zero()));
      const Pose at(corner.rotation(), corner.translation() + offset);
      std::string why;
      if (!arm_->Reachable(at, &why)) return FailedPrecondition(why);
      out.push_back(Read(at));
    }
  }
  // The sweep itself: row by row at the arm's speed.
  arm_->AddTime((along_row.norm() * rows + along_col.norm()) / 0.1);
  return out;
}

}  // namespace aex::drivers::sim
