#include "scheduler/explanation.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace aex::scheduler {

namespace {

bool NeedsEscape(char ch) {
  return ch == '"' || ch == '\\' || static_cast<unsigned char>(ch) < 0x20;
}

}  // namespace

void AppendJsonString(std::string_view s, std::string* out) {
  out->push_back('"');
  size_t i = 0;
  while (i < s.size()) {
    size_t run = i;
    while (run < s.size() && !NeedsEscape(s[run])) ++run;
    out->append(s.data() + i, run - i);
    if (run == s.size()) break;
    const char ch = s[run];
    switch (ch) {
      case '"':
        out->append("\\\"");
        break;
      case '\\':
        out->append("\\\\");
        break;
      case '\b':
        out->append("\\b");
        break;
      case '\f':
        out->append("\\f");
        break;
      case '\n':
        out->append("\\n");
        break;
      case '\r':
        out->append("\\r");
        break;
      case '\t':
        out->append("\\t");
        break;
      default: {
        char code[8];
        std::snprintf(code, sizeof code, "\\u%04x", static_cast<unsigned>(ch));
        out->append(code);
      }
    }
    i = run + 1;
  }
  out->push_back('"');
}

void AppendJsonNumber(double v, std::string* out) {
  if (!std::isfinite(v)) {  // as nlohmann::json writes them
    out->append("null");
    return;
  }
  char text[32];
  const std::to_chars_result r = std::to_chars(text, text + sizeof text, v);
  const std::string_view written(text, static_cast<size_t>(r.ptr - text));
  out->append(written);
  // A number with a fraction reads back as one (nlohmann::json writes 1.0, not 1).
  if (written.find_first_of(".e") == std::string_view::npos) out->append(".0");
}

void AppendActivationJson(const Activation& a, std::string* out) {
  out->append("{\"contributions\":[");
  for (size_t i = 0; i < a.contributions.size(); ++i) {
    const Contribution& c = a.contributions[i];
    out->append(i == 0 ? "{\"detail\":" : ",{\"detail\":");
    AppendJsonString(c.detail, out);
    out->append(",\"source\":");
    AppendJsonString(c.source, out);
    out->append(",\"value\":");
    AppendJsonNumber(c.value, out);
    out->push_back('}');
  }
  out->append("],\"descriptor\":");
  AppendJsonString(a.descriptor, out);
  out->append(",\"knowledge_source\":");
  AppendJsonString(a.knowledge_source, out);
  out->append(",\"rating\":");
  AppendJsonNumber(a.rating, out);
  out->append(",\"sensor\":");
  AppendJsonString(a.sensor, out);
  out->append(",\"target\":");
  out->append(std::to_string(a.target));
  out->push_back('}');
}

std::string ActivationText(const Activation& a) {
  std::string text;
  AppendActivationJson(a, &text);
  return text;
}

nlohmann::json ActivationJson(const Activation& a) {
  return nlohmann::json::parse(ActivationText(a));
}

void JsonTextObject::SetString(const std::string& key, std::string_view value) {
  std::string raw;
  AppendJsonString(value, &raw);
  members_[key] = std::move(raw);
}

std::string JsonTextObject::Text() const {
  size_t size = 2;
  for (const auto& [key, raw] : members_) size += key.size() + raw.size() + 4;
  std::string out;
  out.reserve(size);
  out.push_back('{');
  for (const auto& [key, raw] : members_) {
    if (out.size() > 1) out.push_back(',');
    AppendJsonString(key, &out);
    out.push_back(':');
    out.append(raw);
  }
  out.push_back('}');
  return out;
}

}  // namespace aex::scheduler
