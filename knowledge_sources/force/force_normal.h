// The wrist sensor's reading of a face's orientation (section 4.3.2): the statics of a tool
// pushed onto a face, the calibration of the sensor's per-axis scale factors (equations
// 4.13-4.18) and the face normal a corrected reading implies.
//
// A tool pushed along `axis` onto a rigid face of outward normal n meets the normal force N n
// and, when the push has a part along the face, Coulomb friction opposing the slide. Inside
// the friction cone (the push within atan(mu) of -n) the tool sticks and the reaction is the
// push itself, -axis: the reading says nothing of n. Outside it the tool slides and the
// reaction is n turned toward -axis by the friction angle atan(mu). The reference calibrated
// only the scale factors and read the force of a vertical push as the normal; its Table 4.3
// errors (up to 14 deg) are this friction tilt. Here the calibration fits the scale factors and
// the friction coefficient together, from pushes outside the cone on faces whose normals are
// known, and a force normal is the reaction turned back by the friction angle, averaged over
// pushes from opposite sides (whose friction tilts cancel even where mu is off).
#pragma once

#include <optional>
#include <vector>

#include "base/status.h"
#include "geometry/pose.h"

namespace aex::knowledge_sources::force {

using geometry::Vec3;

// The reaction direction (unit) on a tool pushed along `axis` (unit, into the face) onto a
// rigid face of outward unit normal `n`.
Vec3 Reaction(const Vec3& n, const Vec3& axis, double mu);

// The face normal a reaction direction implies: `reaction` turned away from -axis by the
// friction angle, in the plane of both. Nothing when the reaction lies within `min_rad` of
// -axis (the tool stuck: the push was inside the friction cone).
std::optional<Vec3> NormalFromReaction(const Vec3& reaction, const Vec3& axis, double mu,
                                       double min_rad);

// One push: what the wrist read and how it was held.
struct ForceSample {
  Vec3 raw = Vec3::Zero();  // the reading, in the sensor's frame and with its own scale
  Eigen::Quaterniond base_R_sensor = Eigen::Quaterniond::Identity();  // calibrated mount
  Vec3 axis = Vec3::UnitZ();                                          // the push, robot frame
  Vec3 normal = Vec3::UnitZ();  // the face's known outward normal (training samples)
};

struct ForceCalibration {
  Vec3 scale = Vec3::Ones();  // per axis, relative to z's (the readings give directions only)
  double friction_mu = 0;
  // The rotation (a rotation vector, rad, in the sensor's frame) that corrects the mount's
  // calibrated orientation: the fit finds the mount's own error too.
  Vec3 mount_rotation = Vec3::Zero();
  double residual_rad = 0;  // rms angle between the corrected readings and the statics
  double worst_rad = 0;
  int samples = 0;
};

// Equations 4.16-4.18, then into the robot frame: the reaction's direction as the calibration
// corrects the reading.
Vec3 CorrectedReaction(const ForceSample& sample, const ForceCalibration& calibration);

// The scale factors, the friction coefficient and the mount's correction that make the
// samples' corrected readings agree best with the statics of their pushes (least squares on
// the angles, Gauss-Newton).
// Errors: fewer than `min_samples` samples; pushes that do not tell the factors apart (no
// reading with a sizeable x or y part, or none outside the friction cone).
Result<ForceCalibration> Calibrate(const std::vector<ForceSample>& samples, int min_samples);

// The face normal from pushes of one spot (`samples`' normals unused): each corrected reaction
// turned back by the friction angle, averaged. Nothing when every push stuck.
std::optional<Vec3> ForceNormal(const std::vector<ForceSample>& samples,
                                const ForceCalibration& calibration);

// The error to expect of ForceNormal over `pushes` pushes: the calibration's residual, averaged
// down, and what the fit leaves of the mount's error (a tenth of a degree), which does not.
double ForceNormalSigma(const ForceCalibration& calibration, int pushes);

// The angle between two directions, radians (0..pi), accurate near 0 and pi alike.
double AngleBetween(const Vec3& a, const Vec3& b);

// A push direction `tilt_rad` off -n, turned `azimuth_rad` about n.
Vec3 TiltedPush(const Vec3& n, double tilt_rad, double azimuth_rad);

}  // namespace aex::knowledge_sources::force
