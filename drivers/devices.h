// The interfaces through which knowledge sources move the arm and read the sensors. Nothing
// here is simulator-specific: the simulated workcell (drivers/sim/) is one implementation, a
// real cell another. All poses are in the robot base frame, metres and radians.
//
// Every device reports its health and can fail; every call can time out (StatusCode
// kDeadlineExceeded). A failed or unusable device answers calls with kUnavailable and a
// message saying why. Implementations are used from the one exploration thread; they need not
// be thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/status.h"
#include "geometry/pose.h"

namespace aex::drivers {

using geometry::Pose;
using geometry::Vec3;

enum class HealthState { kOk, kDegraded, kFailed, kUnavailable };
const char* Name(HealthState state);

struct Health {
  HealthState state = HealthState::kOk;
  std::string reason;  // why it is not ok
  int64_t uses = 0;    // calls answered so far
};

// --- The arm -------------------------------------------------------------------------------

struct Motion {
  Pose reached;       // the flange pose actually reached (repeatability error included)
  double time_s = 0;  // robot time the motion took
};

struct GuardedMotion {
  Pose reached;
  double time_s = 0;
  bool contact = false;  // stopped because the wrist force passed the limit
  double travelled_m = 0;
  Vec3 force_n = Vec3::Zero();  // wrist force at the stop, robot frame
};

class Arm {
 public:
  virtual ~Arm() = default;
  // Moves the flange to `flange_pose` at up to `speed_m_s`. Errors: kFailedPrecondition when
  // the pose is unreachable (outside the reach envelope, tool tilted past its limit) or the
  // path would collide, with the reason; kDeadlineExceeded; kUnavailable.
  virtual Result<Motion> MoveTo(const Pose& flange_pose, double speed_m_s) = 0;
  // Moves along `direction` (robot frame) from the current pose until the wrist force exceeds
  // `force_limit_n` or `max_distance_m` is covered, whichever comes first.
  virtual Result<GuardedMotion> GuardedMove(const Vec3& direction, double max_distance_m,
                                            double force_limit_n, double speed_m_s) = 0;
  // The operator's abort of the running action: the arm stops where it is and refuses every
  // motion (kAborted) until Release(). Safe to call from another thread or a signal handler.
  virtual void Stop() = 0;
  virtual void Release() = 0;
  // Whether MoveTo(flange_pose) could succeed; `why` says why not.
  virtual bool Reachable(const Pose& flange_pose, std::string* why) const = 0;
  virtual Pose CurrentPose() const = 0;
  // Robot time since start: motion and sensing time summed.
  virtual double RobotTimeS() const = 0;
  virtual Health health() const = 0;
  // flange_T_sensor for "camera" (fixed, not on the flange: base_T_camera), "range",
  // "tactile", "force"; as calibrated, which is not necessarily as built.
  virtual Result<Pose> Mount(const std::string& sensor) const = 0;
};

// --- The camera ----------------------------------------------------------------------------

struct Intrinsics {
  int width = 512, height = 480;
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels
};

struct GreyImage {
  int width = 0, height = 0;
  std::vector<uint8_t> pixels;  // row by row from the top
  uint8_t at(int x, int y) const { return pixels[static_cast<size_t>(y) * width + x]; }
};

struct CameraFrame {
  GreyImage image;
  Intrinsics intrinsics;
  Pose base_T_camera;  // the camera frame: +z along the optical axis, +x right, +y down
};

class Camera {
 public:
  virtual ~Camera() = default;
  virtual Result<CameraFrame> Capture() = 0;
  virtual Health health() const = 0;
};

// --- The point laser range sensor ------------------------------------------------------------

struct RangeReading {
  bool valid = false;
  std::string invalid_reason;  // "out of range", "grazing incidence", "dropout", ...
  bool transient = false;      // invalid by chance (a dropout): taking it again may work
  bool too_close = false;      // invalid: the surface is inside the standoff (look from higher)
  double range_m = 0;          // along the beam from the sensor's window
  Pose base_T_sensor;          // the sensor frame: the beam along +z
  Vec3 point = Vec3::Zero();   // where the beam met the surface, robot frame (when valid)
};

class RangeSensor {
 public:
  virtual ~RangeSensor() = default;
  // One reading with the flange at `flange_pose` (the arm moves there first).
  virtual Result<RangeReading> Point(const Pose& flange_pose) = 0;
  // `samples` readings evenly spaced while the flange moves from `from` to `to`.
  virtual Result<std::vector<RangeReading>> Line(const Pose& from, const Pose& to, int samples) = 0;
  // A grid: rows x cols readings over the rectangle spanned from `corner` by `along_row` and
  // `along_col` (robot frame), the flange orientation held; row-major.
  virtual Result<std::vector<RangeReading>> Grid(const Pose& corner, const Vec3& along_row,
                                                 const Vec3& along_col, int rows, int cols) = 0;
  virtual Health health() const = 0;
};

// --- The tactile pad -------------------------------------------------------------------------

struct TactileImprint {
  int rows = 10, cols = 16;
  double pitch_m = 0;           // between taxel centres
  double full_scale_m = 0;      // how far a taxel is pressed in when it reads 1 (its calibration)
  double first_contact_m = -1;  // how far the pad travelled along its normal before it first
                                // touched anything; -1 when nothing was touched
  double travel_m = 0;          // how far it travelled on from first contact until it carried
                                // the force (the arm's own reading of the press)
  std::vector<float> pressure;  // rows x cols, row-major, 0..1 of full scale
  Pose base_T_pad;              // pad frame: taxel (r, c) at ((c - 7.5) pitch, (r - 4.5) pitch, 0)
  double force_n = 0;           // the normal force actually applied
};

class TactilePad {
 public:
  virtual ~TactilePad() = default;
  // Lowers the pad from `flange_pose` along its normal and presses with `force_n`.
  virtual Result<TactileImprint> Press(const Pose& flange_pose, double force_n) = 0;
  virtual Health health() const = 0;
};

// --- The wrist force/torque sensor -----------------------------------------------------------

struct Wrench {
  Vec3 force_n = Vec3::Zero();  // in the sensor frame, uncalibrated scale factors applied
  Vec3 torque_nm = Vec3::Zero();
};

class ForceTorqueSensor {
 public:
  virtual ~ForceTorqueSensor() = default;
  virtual Result<Wrench> Read() = 0;
  virtual Health health() const = 0;
};

}  // namespace aex::drivers
