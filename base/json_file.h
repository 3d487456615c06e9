// Reading JSON input files — scenes, rules, orders, configuration — so that no file can crash
// or hang the program and every mistake is reported with where it is and what was expected:
//
//  - only a regular file is read (not a directory, a FIFO or a device), and at most
//    JsonLimits::max_bytes of it;
//  - nesting deeper than JsonLimits::max_depth is refused before the parser sees it (the
//    parser and every later walk of the value recurse);
//  - a key given twice in one object is refused (the last would silently win);
//  - a number too large for a double (1e400) is refused, as is malformed JSON, with the line
//    and column;
//  - JsonPath names the place of a value inside the file ("scene.json: objects[2].shape"),
//    CheckKeys refuses a missing or unknown key with the closest known one ("did you mean").
//
// Pure functions and values; thread-safe.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "base/status.h"

namespace aex {

struct JsonLimits {
  size_t max_bytes = 16u << 20;  // 16 MiB
  int max_depth = 64;
};

// Parses `text`; `name` names it in messages ("rules/costs.json").
Result<nlohmann::json> ParseJsonText(const std::string& name, const std::string& text,
                                     const JsonLimits& limits = {});
// Reads and parses the file at `path`; `what` says what it is for messages ("scene file").
Result<nlohmann::json> ReadJsonFile(const std::string& path, const std::string& what,
                                    const JsonLimits& limits = {});

// A value shown in a message: its JSON text, cut at `max_chars`.
std::string Shown(const nlohmann::json& value, size_t max_chars = 60);
// Levenshtein distance.
size_t EditDistance(const std::string& a, const std::string& b);
// The one of `names` close enough to `got` to be what was meant (a typo), else "".
std::string ClosestName(const std::string& got, const std::vector<std::string>& names);
// " (did you mean 'x'?)" with ClosestName, or "".
std::string DidYouMean(const std::string& got, const std::vector<std::string>& names);

// Where a value is: the file, then the key path inside it.
class JsonPath {
 public:
  explicit JsonPath(std::string file) : file_(std::move(file)) {}
  JsonPath At(const std::string& key) const;
  JsonPath At(size_t index) const;
  // "FILE: PATH: what" (or "FILE: what" at the top) as an InvalidArgument.
  Status Error(const std::string& what) const;
  std::string text() const;

 private:
  std::string file_, path_;
};

// `j` must be an object with every required key and no key outside required and optional.
Status CheckKeys(const JsonPath& where, const nlohmann::json& j,
                 const std::vector<std::string>& required,
                 const std::vector<std::string>& optional);
// The string at `key` (which must be there and not empty).
Result<std::string> GetString(const JsonPath& where, const nlohmann::json& j, const char* key);
// The finite number at `key`, within [min, max].
Result<double> GetNumber(const JsonPath& where, const nlohmann::json& j, const char* key,
                         double min, double max);

}  // namespace aex
