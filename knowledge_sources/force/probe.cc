#include "knowledge_sources/force/probe.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "knowledge_sources/common/observation.h"
#include "knowledge_sources/common/retry.h"

namespace aex::knowledge_sources::force {

using namespace aex::blackboard;
using geometry::Pose;

namespace {

// The tool pointing straight down with its tip at `tip`.
Pose Down(const Vec3& tip) { return Pose::FromRpy(tip, M_PI, 0, 0); }

Result<Vec3> ReadMean(const Probe& probe, int readings) {
  Vec3 sum = Vec3::Zero();
  for (int i = 0; i < readings; ++i) {
    Result<drivers::Wrench> w = RetryOnTimeout([&] { return probe.sensor->Read(); });
    if (!w.ok()) return w.status();
    sum += w->force_n;
  }
  return Vec3(sum / readings);
}

Result<Vec3> VectorFrom(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3 || !j[key][0].is_number() ||
      !j[key][1].is_number() || !j[key][2].is_number()) {
    return InvalidArgument(std::string("calibration: '") + key + "' must be three numbers");
  }
  return Vec3(j[key][0].get<double>(), j[key][1].get<double>(), j[key][2].get<double>());
}

}  // namespace

bool OpenProbe(const Devices& devices, ActionBatch* batch, Probe* probe) {
  return OpenMounted(devices.force, devices.arm, "force", "wrist force sensor", batch, probe);
}

Result<Touch> TouchDown(const Probe& probe, const Vec3& at, double limit_n, double table_z) {
  Result<drivers::Motion> over = probe.arm->MoveTo(Down(at), 0);
  if (!over.ok()) return over.status();
  const double search_m = over->reached.translation().z() - (table_z + 0.001);
  Result<drivers::GuardedMotion> g = probe.arm->GuardedMove(-Vec3::UnitZ(), search_m, limit_n, 0);
  if (!g.ok()) return g.status();
  if (!g->contact) {
    char where[64];
    std::snprintf(where, sizeof where, " at (%.4f, %.4f)", at.x(), at.y());
    return NotFound("no contact: nothing under the tool above the table" + std::string(where));
  }
  Result<drivers::Wrench> w = RetryOnTimeout([&] { return probe.sensor->Read(); });
  if (!w.ok()) return w.status();
  return Touch{g->reached.translation(), w->force_n};
}

void Lift(const Probe& probe, double clear_z) {
  const double up = clear_z - probe.arm->CurrentPose().translation().z();
  if (up > 0) (void)probe.arm->GuardedMove(Vec3::UnitZ(), up, 1e6, 0);
}

Result<Push> PushAlong(const Probe& probe, const Vec3& at, const Vec3& axis, double roll_rad,
                       double clear_z, double limit_n) {
  const Vec3 a = axis.normalized();
  const Eigen::Quaterniond q =
      Eigen::AngleAxisd(roll_rad, a) * Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), a);
  const Vec3 start = at - 0.015 * a;
  const Pose over(q, Vec3(start.x(), start.y(), std::max(clear_z, start.z())));
  const Pose at_start(q, start);
  std::string why;
  for (const Pose* p : {&over, &at_start}) {
    if (!probe.arm->Reachable(*p, &why)) return FailedPrecondition(why);
  }
  Lift(probe, clear_z);
  Result<drivers::Motion> m = probe.arm->MoveTo(over, 0);
  if (m.ok()) m = probe.arm->MoveTo(at_start, 0);
  if (!m.ok()) return m.status();
  Result<drivers::GuardedMotion> g = probe.arm->GuardedMove(a, 0.03, limit_n, 0);
  if (!g.ok()) return g.status();
  if (!g->contact) {
    Lift(probe, clear_z);
    return NotFound("no contact: the push met nothing within 30 mm");
  }
  Result<Vec3> raw = ReadMean(probe, 10);
  const Pose reached = probe.arm->CurrentPose();
  (void)probe.arm->GuardedMove(-a, 0.015, 1e6, 0);  // back out of the contact
  Lift(probe, clear_z);
  if (!raw.ok()) return raw.status();
  Push push;
  push.sample.raw = *raw;
  push.sample.base_R_sensor = (reached * probe.mount).rotation();
  push.sample.axis = reached.Rotate(Vec3::UnitZ());
  push.contact = reached.translation();
  return push;
}

std::vector<ForceSample> PushesOnFace(const Probe& probe, const geometry::Plane& face,
                                      const Vec3& at, const Vec3& about,
                                      const std::vector<Vec3>& sets, size_t wanted, double clear_z,
                                      double limit_n, nlohmann::json* log) {
  constexpr double kOnPlaneM = 0.001, kNearSpotM = 0.006;
  std::vector<ForceSample> out;
  for (const Vec3& set : sets) {
    if (out.size() >= wanted) break;
    const Vec3 axis = TiltedPush(about, set.x(), set.y());
    Result<Push> p = PushAlong(probe, at, axis, set.z(), clear_z, limit_n);
    nlohmann::json entry{{"tilt_deg", set.x() * 180 / M_PI}, {"axis", Json(axis)}};
    if (!p.ok()) {
      entry["failed"] = p.status().message();
    } else if (std::abs(face.SignedDistance(p->contact)) > kOnPlaneM ||
               (p->contact - at).norm() > kNearSpotM) {
      entry["failed"] = "the push stopped off the face (another face, or its edge)";
    } else {
      p->sample.normal = face.normal();
      entry["raw"] = Json(p->sample.raw);
      out.push_back(p->sample);
    }
    log->push_back(entry);
  }
  return out;
}

StoredCalibration ReadCalibration(const blackboard::State& state, double now_s) {
  StoredCalibration out;
  const Descriptor* newest = nullptr;
  for (EntityId w : state.EntitiesOfKind(EntityKind::kWorkspace)) {
    const Descriptor* d = state.Current(w, "workspace.force_calibration");
    if (d != nullptr && (newest == nullptr || d->recorded_at > newest->recorded_at)) newest = d;
  }
  out.descriptor = newest;
  if (newest == nullptr) {
    out.why =
        "uncalibrated: no force calibration on the blackboard (aexd calibrate force); "
        "the wrist's scale factors and the friction are unknown";
    return out;
  }
  const nlohmann::json j =
      nlohmann::json::parse(std::get<JsonText>(newest->value).text, nullptr, false);
  Result<ForceCalibration> c = CalibrationFromJson(j);
  if (!c.ok()) {
    out.why = "uncalibrated: the stored calibration does not read: " + c.status().message();
    return out;
  }
  out.calibration = *c;
  // Its age from the date it was made (a calibration carried into another cell's blackboard is
  // posted later than that).
  const double made = ParseIsoDate(j.value("date", "")).value_or(newest->recorded_at);
  const double age_days = (now_s - made) / 86400;
  char text[200];
  const double valid_s = j.value("valid_days", kCalibrationMaxAgeS / 86400) * 86400;
  if (now_s - made > valid_s) {
    out.state = StoredCalibration::State::kStale;
    std::snprintf(text, sizeof text,
                  "stale: the force calibration of %s is %.0f days old, beyond the %.0f days "
                  "it is trusted for (aexd calibrate force)",
                  IsoDate(made).c_str(), age_days, valid_s / 86400);
  } else {
    out.state = StoredCalibration::State::kFresh;
    std::snprintf(text, sizeof text,
                  "calibrated %s: force normals within %.2f deg rms over %d pushes",
                  IsoDate(made).c_str(), c->residual_rad * 180 / M_PI, c->samples);
  }
  out.why = text;
  return out;
}

nlohmann::json CalibrationJson(const ForceCalibration& c) {
  return {{"format", kCalibrationFormat},
          {"scale", Json(c.scale)},
          {"friction_mu", c.friction_mu},
          {"mount_rotation_rad", Json(c.mount_rotation)},
          {"residual_deg", c.residual_rad * 180 / M_PI},
          {"worst_deg", c.worst_rad * 180 / M_PI},
          {"samples", c.samples},
          {"valid_days", kCalibrationMaxAgeS / 86400}};
}

Result<ForceCalibration> CalibrationFromJson(const nlohmann::json& j) {
  if (!j.is_object()) return InvalidArgument("calibration: expected a JSON object");
  if (j.value("format", "") != kCalibrationFormat)
    return InvalidArgument(std::string("calibration: 'format' must be \"") + kCalibrationFormat +
                           "\"");
  if (!j.contains("date") || !j["date"].is_string() ||
      !ParseIsoDate(j["date"].get<std::string>())) {
    return InvalidArgument(
        "calibration: 'date' must be the time it was made, as 2026-12-18T06:30:00Z");
  }
  ForceCalibration c;
  Result<Vec3> scale = VectorFrom(j, "scale");
  if (!scale.ok()) return scale.status();
  c.scale = *scale;
  if (!(c.scale.minCoeff() > 0)) return InvalidArgument("calibration: scale factors must be > 0");
  Result<Vec3> mount = VectorFrom(j, "mount_rotation_rad");
  if (!mount.ok()) return mount.status();
  if (!(mount->norm() < 0.2))
    return InvalidArgument("calibration: 'mount_rotation_rad' must be a small rotation (< 0.2)");
  c.mount_rotation = *mount;
  for (const char* key : {"friction_mu", "residual_deg", "worst_deg", "samples"}) {
    if (!j.contains(key) || !j[key].is_number())
      return InvalidArgument(std::string("calibration: '") + key + "' must be a number");
  }
  c.friction_mu = j["friction_mu"].get<double>();
  c.residual_rad = j["residual_deg"].get<double>() * M_PI / 180;
  c.worst_rad = j["worst_deg"].get<double>() * M_PI / 180;
  c.samples = j["samples"].get<int>();
  if (!(c.friction_mu >= 0)) return InvalidArgument("calibration: friction_mu must be >= 0");
  return c;
}

nlohmann::json Json(const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

Observation Readings(const std::string& kind, const nlohmann::json& meta) {
  const std::string text = meta.dump();
  return JsonObservation(kind, "force", text, text);
}

double NowS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::optional<double> ParseIsoDate(const std::string& text) {
  std::tm tm{};
  const char* end = strptime(text.c_str(), "%Y-%m-%dT%H:%M:%SZ", &tm);
  if (end == nullptr || *end != '\0') return std::nullopt;
  return static_cast<double>(timegm(&tm));
}

std::string IsoDate(double unix_s) {
  const std::time_t t = static_cast<std::time_t>(unix_s);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

}  // namespace aex::knowledge_sources::force
