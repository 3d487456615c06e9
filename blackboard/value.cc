#include "blackboard/value.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>

namespace aex::blackboard {

using geometry::Vec3;
using nlohmann::json;

namespace {

constexpr std::array<std::pair<ValueType, const char*>, 10> kTypes = {{
    {ValueType::kCount, "count"},
    {ValueType::kScalar, "scalar"},
    {ValueType::kText, "text"},
    {ValueType::kPoint, "point"},
    {ValueType::kPoints, "points"},
    {ValueType::kBox, "box"},
    {ValueType::kPlane, "plane"},
    {ValueType::kSegment, "segment"},
    {ValueType::kEntities, "entities"},
    {ValueType::kJson, "json"},
}};

json Vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

bool Finite(const Vec3& v) { return v.allFinite(); }

Result<Vec3> ParseVec(const json& j, const char* what) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() ||
      !j[2].is_number()) {
    return InvalidArgument(std::string(what) + ": expected an array of three numbers, got " +
                           j.dump());
  }
  return Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

struct ToJsonVisitor {
  json operator()(int64_t v) const { return v; }
  json operator()(double v) const { return v; }
  json operator()(const std::string& v) const { return v; }
  json operator()(const Vec3& v) const { return Vec(v); }
  json operator()(const std::vector<Vec3>& v) const {
    json a = json::array();
    for (const Vec3& p : v) a.push_back(Vec(p));
    return a;
  }
  json operator()(const geometry::Box3& b) const {
    return json{{"min", Vec(b.min())}, {"max", Vec(b.max())}};
  }
  json operator()(const geometry::Plane& p) const {
    return json{{"normal", Vec(p.normal())}, {"offset", p.offset()}};
  }
  json operator()(const geometry::Segment3& s) const {
    return json{{"a", Vec(s.a)}, {"b", Vec(s.b)}};
  }
  json operator()(const std::vector<EntityId>& v) const { return json(v); }
  json operator()(const JsonText& v) const { return json::parse(v.text, nullptr, false); }
};

}  // namespace

const char* Name(ValueType type) {
  for (const auto& [t, name] : kTypes) {
    if (t == type) return name;
  }
  return "?";
}

std::optional<ValueType> ParseValueType(std::string_view name) {
  for (const auto& [t, text] : kTypes) {
    if (name == text) return t;
  }
  return std::nullopt;
}

ValueType TypeOf(const Value& value) { return static_cast<ValueType>(value.index()); }

Status Validate(const Value& value) {
  const ValueType type = TypeOf(value);
  const std::string what = std::string("a ") + Name(type) + " value";
  switch (type) {
    case ValueType::kScalar:
      if (!std::isfinite(std::get<double>(value))) return InvalidArgument(what + " is not finite");
      break;
    case ValueType::kPoint:
      if (!Finite(std::get<Vec3>(value))) return InvalidArgument(what + " is not finite");
      break;
    case ValueType::kPoints:
      for (const Vec3& p : std::get<std::vector<Vec3>>(value)) {
        if (!Finite(p)) return InvalidArgument(what + " has a point that is not finite");
      }
      break;
    case ValueType::kBox: {
      const auto& b = std::get<geometry::Box3>(value);
      if (b.empty() || !b.min().allFinite() || !b.max().allFinite()) {
        return InvalidArgument(what + " is empty or not finite; expected min <= max");
      }
      break;
    }
    case ValueType::kPlane: {
      const auto& p = std::get<geometry::Plane>(value);
      if (!Finite(p.normal()) || !std::isfinite(p.offset()) ||
          std::abs(p.normal().norm() - 1.0) > 1e-9) {
        return InvalidArgument(what + " needs a finite unit normal and a finite offset");
      }
      break;
    }
    case ValueType::kSegment: {
      const auto& s = std::get<geometry::Segment3>(value);
      if (!Finite(s.a) || !Finite(s.b)) return InvalidArgument(what + " is not finite");
      break;
    }
    case ValueType::kEntities:
      for (EntityId id : std::get<std::vector<EntityId>>(value)) {
        if (id <= 0)
          return InvalidArgument(what + " lists entity id " + std::to_string(id) +
                                 "; ids start at 1");
      }
      break;
    case ValueType::kJson:
      if (!json::accept(std::get<JsonText>(value).text)) {
        return InvalidArgument(what + " is not valid JSON");
      }
      break;
    case ValueType::kCount:
    case ValueType::kText:
      break;
  }
  return Status::Ok();
}

namespace {

// Shortest text that reads back to the same double, with ".0" on whole numbers (as
// nlohmann::json writes them). Values are finite here (Validate checks before storing).
void AppendNumber(std::string* out, double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  (void)ec;
  out->append(buf, end);
  if (std::find_if(buf, end, [](char c) { return c == '.' || c == 'e' || c == 'n' || c == 'i'; }) ==
      end) {
    out->append(".0");
  }
}

void AppendVec(std::string* out, const Vec3& v) {
  out->push_back('[');
  AppendNumber(out, v.x());
  out->push_back(',');
  AppendNumber(out, v.y());
  out->push_back(',');
  AppendNumber(out, v.z());
  out->push_back(']');
}

}  // namespace

std::string ToJson(const Value& value) {
  // The forms written most (points, planes, boxes, numbers) without building a JSON tree.
  std::string out;
  switch (TypeOf(value)) {
    case ValueType::kScalar:
      AppendNumber(&out, std::get<double>(value));
      return out;
    case ValueType::kCount:
      return std::to_string(std::get<int64_t>(value));
    case ValueType::kPoint:
      AppendVec(&out, std::get<Vec3>(value));
      return out;
    case ValueType::kPlane: {
      const auto& p = std::get<geometry::Plane>(value);
      out = "{\"normal\":";
      AppendVec(&out, p.normal());
      out += ",\"offset\":";
      AppendNumber(&out, p.offset());
      out.push_back('}');
      return out;
    }
    case ValueType::kBox: {
      const auto& b = std::get<geometry::Box3>(value);
      out = "{\"max\":";
      AppendVec(&out, b.max());
      out += ",\"min\":";
      AppendVec(&out, b.min());
      out.push_back('}');
      return out;
    }
    default:
      return std::visit(ToJsonVisitor{}, value).dump();
  }
}

Result<Value> FromJson(ValueType type, std::string_view text) {
  const json j = json::parse(text, nullptr, false);
  const std::string expected = std::string("a ") + Name(type) + " value";
  if (j.is_discarded())
    return InvalidArgument(expected + " is not valid JSON: " + std::string(text));
  switch (type) {
    case ValueType::kCount:
      if (!j.is_number_integer()) return InvalidArgument(expected + ": expected an integer");
      return Value(j.get<int64_t>());
    case ValueType::kScalar:
      if (!j.is_number()) return InvalidArgument(expected + ": expected a number");
      return Value(j.get<double>());
    case ValueType::kText:
      if (!j.is_string()) return InvalidArgument(expected + ": expected a string");
      return Value(j.get<std::string>());
    case ValueType::kPoint: {
      Result<Vec3> p = ParseVec(j, expected.c_str());
      if (!p.ok()) return p.status();
      return Value(*p);
    }
    case ValueType::kPoints: {
      if (!j.is_array()) return InvalidArgument(expected + ": expected an array of points");
      std::vector<Vec3> points;
      for (const json& e : j) {
        Result<Vec3> p = ParseVec(e, expected.c_str());
        if (!p.ok()) return p.status();
        points.push_back(*p);
      }
      return Value(std::move(points));
    }
    case ValueType::kBox: {
      if (!j.is_object() || !j.contains("min") || !j.contains("max")) {
        return InvalidArgument(expected + ": expected {\"min\": [...], \"max\": [...]}");
      }
      Result<Vec3> lo = ParseVec(j["min"], "box min");
      Result<Vec3> hi = ParseVec(j["max"], "box max");
      if (!lo.ok()) return lo.status();
      if (!hi.ok()) return hi.status();
      return Value(geometry::Box3(*lo, *hi));
    }
    case ValueType::kPlane: {
      if (!j.is_object() || !j.contains("normal") || !j.contains("offset") ||
          !j["offset"].is_number()) {
        return InvalidArgument(expected + ": expected {\"normal\": [...], \"offset\": d}");
      }
      Result<Vec3> n = ParseVec(j["normal"], "plane normal");
      if (!n.ok()) return n.status();
      Result<geometry::Plane> p = geometry::Plane::Create(*n, j["offset"].get<double>());
      if (!p.ok()) return p.status();
      return Value(*p);
    }
    case ValueType::kSegment: {
      if (!j.is_object() || !j.contains("a") || !j.contains("b")) {
        return InvalidArgument(expected + ": expected {\"a\": [...], \"b\": [...]}");
      }
      Result<Vec3> a = ParseVec(j["a"], "segment a");
      Result<Vec3> b = ParseVec(j["b"], "segment b");
      if (!a.ok()) return a.status();
      if (!b.ok()) return b.status();
      return Value(geometry::Segment3{*a, *b});
    }
    case ValueType::kEntities: {
      if (!j.is_array()) return InvalidArgument(expected + ": expected an array of entity ids");
      std::vector<EntityId> ids;
      for (const json& e : j) {
        if (!e.is_number_integer()) return InvalidArgument(expected + ": ids must be integers");
        ids.push_back(e.get<EntityId>());
      }
      return Value(std::move(ids));
    }
    case ValueType::kJson:
      return Value(JsonText{j.dump()});
  }
  return InvalidArgument("unknown value type");
}

}  // namespace aex::blackboard
