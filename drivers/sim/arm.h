// SimArm: the simulated manipulator (the reference's Cincinnati Milacron T3-726): a reach
// shell about the shoulder, a limit on how far the tool may tilt from pointing down, a
// repeatability error on every move, motion time from distance and speed, collisions of the
// tool with objects, guarded moves that stop on contact force, and objects dislodged when
// pushed past their fault threshold. Sensor mounts are known relative to the flange with a
// calibration error: Mount() reports the calibrated pose, the devices use the true one.
//
// The flange frame: +z along the tool, pointing down when the tool is vertical.
#pragma once

#include <atomic>
#include <map>
#include <random>

#include "drivers/devices.h"
#include "drivers/sim/profiles.h"
#include "drivers/sim/world.h"

namespace aex::drivers::sim {

class SimArm final : public Arm {
 public:
  SimArm(World* world, const Profiles& profiles);

  Result<Motion> MoveTo(const Pose& flange_pose, double speed_m_s) override;
  Result<GuardedMotion> GuardedMove(const Vec3& direction, double max_distance_m,
                                    double force_limit_n, double speed_m_s) override;
  void Stop() override { stopped_.store(true); }
  void Release() override { stopped_.store(false); }
  bool Reachable(const Pose& flange_pose, std::string* why) const override;
  Pose CurrentPose() const override { return pose_; }
  double RobotTimeS() const override { return time_s_; }
  Health health() const override { return health_; }
  Result<Pose> Mount(const std::string& sensor) const override;

  // For the simulated sensors: the mount as built, and time they spend sensing.
  Pose TrueMount(const std::string& sensor) const;
  void AddTime(double seconds) { time_s_ += seconds; }
  // The contact force the tool tip feels at the current pose (robot frame).
  Vec3 ContactForce() const;

  // Every pose reached, in order (tests assert the path a mechanism took).
  const std::vector<Pose>& path() const { return path_; }

 private:
  World* world_;
  Vec3 shoulder_;
  double reach_min_, reach_max_, max_tilt_rad_, repeatability_, default_speed_, settle_s_,
      tool_radius_;
  Pose pose_;
  double time_s_ = 0;
  Health health_;
  std::mt19937_64 rng_;
  std::map<std::string, Pose> true_mounts_, reported_mounts_;
  std::vector<Pose> path_;
  std::vector<char> dislodged_;
  std::atomic<bool> stopped_{false};
};

}  // namespace aex::drivers::sim
