// The tool tip as a probe: the wrist sensor with the arm's guarded moves, as the force
// mechanisms use them (touches straight down, pushes along any direction), and the wrist's
// calibration as the blackboard keeps it.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "blackboard/action_batch.h"
#include "blackboard/state.h"
#include "geometry/box.h"
#include "geometry/plane.h"
#include "knowledge_sources/common/flange.h"
#include "knowledge_sources/force/force_normal.h"
#include "knowledge_sources/knowledge_source.h"

namespace aex::knowledge_sources::force {

using Probe = Mounted<drivers::ForceTorqueSensor>;

// How hard a push presses: firm enough that the wrist's noise (some 0.05 N an axis) is a
// fraction of a degree, light enough for a foam.
inline constexpr double kPushN = 5.0;

// Fails the batch when the wrist sensor or the arm is missing.
bool OpenProbe(const Devices& devices, blackboard::ActionBatch* batch, Probe* probe);

struct Touch {
  Vec3 point;                 // the tool tip where the force passed the limit
  Vec3 force = Vec3::Zero();  // what the wrist read there (its own frame, its own scale)
};

// From above `at`, down until the force passes `limit_n`, but not onto the table (1 mm above
// `table_z`): contact there is no contact with the object. The wrist is read at the stop.
Result<Touch> TouchDown(const Probe& probe, const Vec3& at, double limit_n, double table_z);

// Lifts the tool straight up to `clear_z` (a guarded move: a planned motion would count the
// touched surface as a collision). Best effort.
void Lift(const Probe& probe, double clear_z);

// A push of the tool along `axis` (unit, robot frame) onto the spot `at`, the tool rolled
// `roll_rad` about its axis: from `clear_z` over the start 15 mm back along the axis, down to
// the start, along the axis until the force passes `limit_n`, the wrist read (the mean of
// ten readings), back out and up to `clear_z`. Errors: the poses out of reach (kFailed-
// Precondition, with the limit), no contact within 30 mm (kNotFound), the sensor's.
struct Push {
  ForceSample sample;  // raw reading, sensor orientation, axis (normal left for the caller)
  Vec3 contact;        // the tool tip at the stop
};
Result<Push> PushAlong(const Probe& probe, const Vec3& at, const Vec3& axis, double roll_rad,
                       double clear_z, double limit_n);

// Up to `wanted` pushes on the spot `at` of the face `face`, one for each (tilt from -about,
// azimuth about `about`, roll) of `sets` until that many stopped on the face (within 1 mm of its
// plane and 6 mm of the spot); each sample carries the face's normal. `log` gets a line a push.
std::vector<ForceSample> PushesOnFace(const Probe& probe, const geometry::Plane& face,
                                      const Vec3& at, const Vec3& about,
                                      const std::vector<Vec3>& sets, size_t wanted, double clear_z,
                                      double limit_n, nlohmann::json* log);

// The calibration on the blackboard (the workspace's "workspace.force_calibration") and how it
// stands.
struct StoredCalibration {
  enum class State { kNone, kFresh, kStale };
  State state = State::kNone;
  ForceCalibration calibration;
  std::string why;  // "calibrated 2026-12-18T06:30:00Z: ...", "no calibration ...", "stale: ..."
  // The newest "workspace.force_calibration" (its JSON has the faces and the tests), or null.
  const blackboard::Descriptor* descriptor = nullptr;
};
// A calibration older than this is stale: the wrist's factors drift.
inline constexpr double kCalibrationMaxAgeS = 30 * 86400.0;
StoredCalibration ReadCalibration(const blackboard::State& state, double now_s);

// The calibration's descriptor value (a calibration file is the same JSON), and back. Errors
// name the key that is wrong.
inline constexpr char kCalibrationFormat[] = "aex-force-calibration/1";
nlohmann::json CalibrationJson(const ForceCalibration& c);
Result<ForceCalibration> CalibrationFromJson(const nlohmann::json& j);

nlohmann::json Json(const Vec3& v);

// An observation of the wrist's readings, the numbers in its meta JSON (and as its data).
blackboard::Observation Readings(const std::string& kind, const nlohmann::json& meta);

// The wall clock, Unix seconds, and as ISO 8601 (UTC).
double NowS();
std::string IsoDate(double unix_s);
std::optional<double> ParseIsoDate(const std::string& text);

}  // namespace aex::knowledge_sources::force
