#include "knowledge_sources/range/scan.h"

#include <Eigen/Geometry>
#include <algorithm>

#include "knowledge_sources/common/retry.h"

namespace aex::knowledge_sources::range {

using geometry::Pose;
using geometry::Vec2;
using geometry::Vec3;

blackboard::Observation ScanObservation(const std::vector<drivers::RangeReading>& readings,
                                        const std::string& kind, const std::string& meta_json) {
  std::string body = "[";
  char buf[96];
  for (size_t i = 0; i < readings.size(); ++i) {
    if (i > 0) body += ",";
    const drivers::RangeReading& r = readings[i];
    if (!r.valid) {
      body += "null";
      continue;
    }
    std::snprintf(buf, sizeof buf, "[%.6f,%.6f,%.6f]", r.point.x(), r.point.y(), r.point.z());
    body += buf;
  }
  body += "]";
  blackboard::Observation o;
  o.info.kind = kind;
  o.info.sensor = "range";
  o.info.encoding = "json";
  if (!readings.empty()) o.info.sensor_pose = readings.front().base_T_sensor;
  o.info.meta_json = meta_json;
  o.data.assign(body.begin(), body.end());
  return o;
}

std::vector<Vec2> Profile::Heights() const {
  std::vector<Vec2> out;
  const size_t n = readings.size();
  for (size_t i = 0; i < n; ++i) {
    if (!readings[i].valid) continue;
    const double s = n > 1 ? length_m * static_cast<double>(i) / static_cast<double>(n - 1) : 0.0;
    out.emplace_back(s, readings[i].point.z());
  }
  return out;
}

std::vector<Vec3> Profile::Points() const {
  std::vector<Vec3> out;
  for (const drivers::RangeReading& r : readings) {
    if (r.valid) out.push_back(r.point);
  }
  return out;
}

Result<Profile> ScanDown(drivers::RangeSensor& laser, const Pose& flange_T_sensor, const Vec2& a,
                         const Vec2& b, double window_z, int samples) {
  const Vec3 down = -Vec3::UnitZ();
  Result<std::vector<drivers::RangeReading>> r = RetryOnTimeout([&] {
    return laser.Line(FlangeFor(flange_T_sensor, Vec3(a.x(), a.y(), window_z), down),
                      FlangeFor(flange_T_sensor, Vec3(b.x(), b.y(), window_z), down), samples);
  });
  if (!r.ok()) return r.status();
  Profile p;
  p.readings = std::move(*r);
  p.length_m = (b - a).norm();
  // A surface inside the standoff is taller than the window allowed for: the line again from
  // higher up (the measuring range higher by 75 mm each time), each reading the first valid.
  for (int raise = 1; raise <= 2; ++raise) {
    const bool close = std::any_of(p.readings.begin(), p.readings.end(),
                                   [](const drivers::RangeReading& x) { return x.too_close; });
    if (!close) break;
    const double z = window_z + 0.075 * raise;
    Result<std::vector<drivers::RangeReading>> higher = RetryOnTimeout([&] {
      return laser.Line(FlangeFor(flange_T_sensor, Vec3(a.x(), a.y(), z), down),
                        FlangeFor(flange_T_sensor, Vec3(b.x(), b.y(), z), down), samples);
    });
    if (!higher.ok()) return higher.status();
    for (size_t i = 0; i < p.readings.size() && i < higher->size(); ++i) {
      if (p.readings[i].too_close) p.readings[i] = (*higher)[i];
    }
  }
  return p;
}

double WindowHeight(double table_z, double top_z) {
  // 130 mm over the table sees it and anything up to 70 mm tall; a taller object puts the
  // window 65 mm over its top (the table is then out of range).
  return std::max(table_z + 0.13, top_z + 0.065);
}

}  // namespace aex::knowledge_sources::range
