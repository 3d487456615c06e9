// Reading the rules' JSON files with errors that name the file, the entry and what was
// expected ("rules/costs.json: sensors[1] (range): extracts[3]: missing key 'cost'"). Shared by
// the rule loaders of scheduler/; not a public interface.
#pragma once

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "base/json_file.h"
#include "base/status.h"
#include "rules/rulebook.h"

namespace aex::rules::rules_json {

using nlohmann::json;

// Where in which file: "rules/costs.json: sensors[1] (range): extracts[3]".
class Where {
 public:
  explicit Where(std::string file) : text_(std::move(file)) {}
  Where At(const std::string& part) const { return Where(text_ + ": " + part); }
  Status Error(const std::string& what) const { return InvalidArgument(text_ + ": " + what); }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

inline std::string Quoted(const std::string& s) { return "'" + s + "'"; }

inline std::string TypeName(const json& j) { return j.type_name(); }

// "expected one of a, b, c" with the closest name first when it is close.
inline std::string ExpectedOneOf(const std::string& got, const std::vector<std::string>& names) {
  const std::string best = ClosestName(got, names);
  std::string out = best.empty() ? "" : "did you mean " + Quoted(best) + "? ";
  out += "expected one of ";
  for (size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out;
}

// Parsed through the one JSON reader (base/json_file.h): depth, size, duplicate keys and
// numbers out of range are refused with the file's name.
inline Result<json> ParseJson(const RulesText& file) { return ParseJsonText(file.name, file.text); }

// Checks that `j` is an object with only the allowed keys and all the required ones.
inline Status CheckKeys(const Where& where, const json& j, const std::vector<std::string>& required,
                        const std::vector<std::string>& optional) {
  if (!j.is_object()) return where.Error("expected an object, got " + TypeName(j));
  for (const auto& key : required) {
    if (!j.contains(key)) return where.Error("missing key " + Quoted(key));
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    const bool known = std::find(required.begin(), required.end(), it.key()) != required.end() ||
                       std::find(optional.begin(), optional.end(), it.key()) != optional.end();
    if (!known) {
      std::vector<std::string> all = required;
      all.insert(all.end(), optional.begin(), optional.end());
      return where.Error("unknown key " + Quoted(it.key()) + "; " + ExpectedOneOf(it.key(), all));
    }
  }
  return Status::Ok();
}

inline Result<std::string> GetString(const Where& where, const json& j, const char* key,
                                     bool allow_empty = false) {
  if (!j.contains(key)) return std::string();
  const json& v = j[key];
  if (!v.is_string()) {
    return where.Error(Quoted(key) + " must be a string, got " + TypeName(v));
  }
  std::string s = v.get<std::string>();
  if (s.empty() && !allow_empty) return where.Error(Quoted(key) + " must not be empty");
  return s;
}

inline Result<double> GetNumber(const Where& where, const json& j, const char* key) {
  const json& v = j[key];
  if (!v.is_number()) return where.Error(Quoted(key) + " must be a number, got " + TypeName(v));
  return v.get<double>();
}

inline Status CheckFormat(const Where& where, const json& root, const std::string& format) {
  if (!root.is_object()) return where.Error("expected a JSON object at the top");
  if (!root.contains("format") || root["format"] != format) {
    return where.Error("'format' must be " + Quoted(format));
  }
  return Status::Ok();
}

}  // namespace aex::rules::rules_json
