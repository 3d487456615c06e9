// Value: what a descriptor says, as one of a few typed forms, and its JSON form as stored
// in the database (readable with sqlite3's json_extract):
//
//   count    int64                     7
//   scalar   double                    0.0254
//   text     string                    "planar"
//   point    Vec3                      [x, y, z]
//   points   vector<Vec3>              [[x, y, z], ...]
//   box      Box3                      {"min": [x, y, z], "max": [x, y, z]}
//   plane    Plane                     {"normal": [nx, ny, nz], "offset": d}   (n·x = d)
//   segment  Segment3                  {"a": [x, y, z], "b": [x, y, z]}
//   entities vector<EntityId>          [3, 4, 9]
//   json     any JSON document         {...}
//
// Value types; thread-compatible.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "base/status.h"
#include "blackboard/types.h"
#include "geometry/box.h"
#include "geometry/plane.h"
#include "geometry/ray.h"

namespace aex::blackboard {

enum class ValueType {
  kCount,
  kScalar,
  kText,
  kPoint,
  kPoints,
  kBox,
  kPlane,
  kSegment,
  kEntities,
  kJson
};

const char* Name(ValueType type);
std::optional<ValueType> ParseValueType(std::string_view name);

// A JSON document held as text (validated when a descriptor is posted).
struct JsonText {
  std::string text;
};

using Value = std::variant<int64_t, double, std::string, geometry::Vec3,
                           std::vector<geometry::Vec3>, geometry::Box3, geometry::Plane,
                           geometry::Segment3, std::vector<EntityId>, JsonText>;

ValueType TypeOf(const Value& value);

// Errors: a non-finite number, an empty box, malformed JSON text.
Status Validate(const Value& value);

// The stored form; compact JSON.
std::string ToJson(const Value& value);
// Parses the stored form of a value of `type`. Errors name what was expected.
Result<Value> FromJson(ValueType type, std::string_view json);

// Uncertainty of a value: a confidence in [0, 1], a row-major covariance matrix, or both. The
// covariance is over the value's numbers (3 x 3 for a point, ...), except for a plane, whose
// 2 x 2 covariance is diag(sigma_normal^2 [rad^2], sigma_offset^2 [m^2]): how far its normal
// may tilt and its offset shift.
struct Uncertainty {
  std::optional<double> confidence;
  std::vector<double> covariance;
};

}  // namespace aex::blackboard
