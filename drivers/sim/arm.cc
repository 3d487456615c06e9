#include "drivers/sim/arm.h"

#include <cmath>
#include <sstream>

#include "geometry/angles.h"

namespace aex::drivers::sim {

namespace {

constexpr double kRigidStiffness = 2e5;  // N/m: a rigid object under the tool

// A fixed calibration error: `metres` and `degrees` in random directions.
Pose CalibrationError(std::mt19937_64& rng, double metres, double degrees) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Vec3 shift = Vec3(g(rng), g(rng), g(rng)).normalized() * metres;
  const Vec3 axis = Vec3(g(rng), g(rng), g(rng)).normalized();
  return Pose(Eigen::Quaterniond(Eigen::AngleAxisd(geometry::Radians(degrees), axis)), shift);
}

}  // namespace

SimArm::SimArm(World* world, const Profiles& p)
    : world_(world),
      shoulder_(p.robot("shoulder_x_m"), p.robot("shoulder_y_m"), p.robot("shoulder_z_m")),
      reach_min_(p.robot("reach_min_m")),
      reach_max_(p.robot("reach_max_m")),
      max_tilt_rad_(geometry::Radians(p.robot("max_tilt_deg"))),
      repeatability_(p.robot("repeatability_m")),
      default_speed_(p.robot("speed_m_s")),
      settle_s_(p.robot("settle_s")),
      tool_radius_(p.robot("tool_radius_m")),
      rng_(world->Stream("arm")),
      dislodged_(world->scene().objects.size(), 0) {
  // Mounts as built: the laser beside the tool, the pad at its end, the wrist sensor 30 mm
  // behind the flange (the tool tip, where contacts happen, is the flange point); all looking
  // along the flange's +z.
  true_mounts_["range"] = Pose::Translation(Vec3(0.03, 0, 0.02));
  true_mounts_["tactile"] = Pose::Translation(Vec3(0, 0, 0.05));
  true_mounts_["force"] = Pose::Translation(Vec3(0, 0, -0.03));  // in the wrist, above the flange
  for (const char* s : {"range", "tactile", "force"}) {
    const Pose error =
        CalibrationError(rng_, p.sensor(s, "calibration_m"), p.sensor(s, "calibration_deg"));
    reported_mounts_[s] = true_mounts_[s] * error;
  }
  // Start above the middle of the workspace, tool down.
  const auto& ws = world->scene().workspace;
  pose_ = Pose::FromRpy(Vec3(ws.Center().x(), ws.Center().y(), ws.max().z() + 0.1), M_PI, 0, 0);
  path_.push_back(pose_);
}

Result<Pose> SimArm::Mount(const std::string& sensor) const {
  auto it = reported_mounts_.find(sensor);
  if (it == reported_mounts_.end()) return NotFound("no sensor '" + sensor + "' on the flange");
  return it->second;
}

Pose SimArm::TrueMount(const std::string& sensor) const { return true_mounts_.at(sensor); }

bool SimArm::Reachable(const Pose& target, std::string* why) const {
  const double r = (target.translation() - shoulder_).norm();
  std::ostringstream s;
  s.precision(3);
  if (r > reach_max_ || r < reach_min_) {
    s << "unreachable: " << r * 1000 << " mm from the shoulder, outside the reach of "
      << reach_min_ * 1000 << "-" << reach_max_ * 1000 << " mm";
    if (why) *why = s.str();
    return false;
  }
  const double tilt =
      std::acos(std::clamp(target.Rotate(Vec3::UnitZ()).dot(-Vec3::UnitZ()), -1.0, 1.0));
  if (tilt > max_tilt_rad_) {
    s << "unreachable: the tool would tilt " << geometry::Degrees(tilt)
      << " deg from vertical, beyond the " << geometry::Degrees(max_tilt_rad_)
      << " deg the wrist allows";
    if (why) *why = s.str();
    return false;
  }
  return true;
}

Result<Motion> SimArm::MoveTo(const Pose& target, double speed) {
  if (stopped_.load()) return Aborted("the arm is stopped (the operator aborted the action)");
  std::string why;
  if (!Reachable(target, &why)) return FailedPrecondition(why);
  if (speed <= 0) speed = default_speed_;
  // The tool must not pass through an object on the way.
  const Vec3 a = pose_.translation(), b = target.translation();
  const int steps = std::max(1, static_cast<int>((b - a).norm() / 0.002));
  for (int i = 1; i <= steps; ++i) {
    const Vec3 x = a + (b - a) * (static_cast<double>(i) / steps);
    int object = -1;
    if (world_->InsideObject(x, tool_radius_ * 0.25, &object) || x.z() < world_->table_z()) {
      std::ostringstream s;
      s.precision(3);
      // The scene's ids are ground truth: a collision names only what it met, not which one.
      s << "collision: the tool would hit " << (object >= 0 ? "an object" : "the table") << " at ("
        << x.x() << ", " << x.y() << ", " << x.z() << ")";
      return FailedPrecondition(s.str());
    }
  }
  std::normal_distribution<double> g(0.0, repeatability_);
  const Pose reached(target.rotation(), b + Vec3(g(rng_), g(rng_), g(rng_)));
  Motion m;
  m.reached = reached;
  m.time_s = (b - a).norm() / speed + settle_s_;
  time_s_ += m.time_s;
  pose_ = reached;
  path_.push_back(pose_);
  return m;
}

Vec3 SimArm::ContactForce() const {
  // The tool tip is the flange point; the force pushes back along the surface normal.
  const Vec3 tip = pose_.translation();
  int object = -1;
  const double depth = world_->Depth(tip, &object);
  if (depth <= 0 || object < 0) {
    const double below = world_->table_z() - tip.z();
    return below > 0 ? Vec3(0, 0, kRigidStiffness * below) : Vec3::Zero();
  }
  const SceneObject& o = world_->scene().objects[object];
  const double k = o.compliant ? o.stiffness_n_per_m : kRigidStiffness;
  return Vec3(0, 0, k * depth);
}

Result<GuardedMotion> SimArm::GuardedMove(const Vec3& direction, double max_distance_m,
                                          double force_limit_n, double speed) {
  if (direction.norm() < 1e-12) return InvalidArgument("a guarded move needs a direction");
  if (speed <= 0) speed = default_speed_ * 0.2;
  const Vec3 d = direction.normalized();
  GuardedMotion g;
  const double step = 0.0002;
  const Pose start = pose_;
  for (double s = step; s <= max_distance_m + 1e-12; s += step) {
    if (stopped_.load()) return Aborted("the arm is stopped (the operator aborted the action)");
    const Pose next(start.rotation(), start.translation() + s * d);
    std::string why;
    if (!Reachable(next, &why)) return FailedPrecondition(why);
    pose_ = next;
    g.travelled_m = s;
    const Vec3 f = ContactForce();
    // Objects pushed past their dislodge threshold move (once).
    for (const Fault& fault : world_->scene().faults) {
      if (fault.mode != "dislodge" || f.norm() <= fault.force_n) continue;
      for (size_t k = 0; k < world_->scene().objects.size(); ++k) {
        if (world_->scene().objects[k].id == fault.object && !dislodged_[k]) {
          int under = -1;
          world_->Depth(pose_.translation(), &under);
          if (under == static_cast<int>(k)) {
            world_->Shift(static_cast<int>(k), fault.shift_m);
            dislodged_[k] = 1;
          }
        }
      }
    }
    if (f.norm() > force_limit_n) {
      g.contact = true;
      g.force_n = f;
      break;
    }
  }
  g.reached = pose_;
  g.time_s = g.travelled_m / speed + settle_s_;
  time_s_ += g.time_s;
  path_.push_back(pose_);
  return g;
}

}  // namespace aex::drivers::sim
