// Explanations as JSON text. A decision's explanation lists every activation it rated with the
// contributions to its rating; with an agenda of 100 activations, building that as a
// nlohmann::json document and writing it out took twice as long as the rating itself, so it is
// written directly as text: the same document, its members in the order nlohmann::json writes
// them (sorted by key). Pure functions; thread-safe.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "scheduler/agenda.h"

namespace aex::scheduler {

// An activation, as decisions store it in their explanation and the service shows it:
// {"contributions": [{"detail", "source", "value"}], "descriptor", "knowledge_source", "rating",
// "sensor", "target"}.
void AppendActivationJson(const Activation& a, std::string* out);
std::string ActivationText(const Activation& a);
nlohmann::json ActivationJson(const Activation& a);

// `s` as a JSON string (quoted, escaped as nlohmann::json escapes it), appended to `out`.
void AppendJsonString(std::string_view s, std::string* out);
// `v` as the shortest text that reads back as `v`, with a fraction or an exponent (1.0, not 1),
// or null when it is not finite, as nlohmann::json writes a double.
void AppendJsonNumber(double v, std::string* out);

// A JSON object made of members given as JSON text; written with its keys sorted.
class JsonTextObject {
 public:
  // `raw` must be one JSON value.
  void SetRaw(const std::string& key, std::string raw) { members_[key] = std::move(raw); }
  void SetString(const std::string& key, std::string_view value);
  std::string Text() const;

 private:
  std::map<std::string, std::string> members_;
};

}  // namespace aex::scheduler
