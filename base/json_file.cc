#include "base/json_file.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

namespace aex {

namespace {

using nlohmann::json;

// Line and column of a byte offset.
std::string Position(const std::string& text, size_t byte) {
  size_t line = 1, column = 1;
  for (size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return std::to_string(line) + ":" + std::to_string(column);
}

// The offset where nesting first goes deeper than `max_depth`, or npos. Strings are skipped.
size_t TooDeepAt(const std::string& text, int max_depth) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return i;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return std::string::npos;
}

std::string Quoted(const std::string& s) { return "'" + s + "'"; }

}  // namespace

Result<json> ParseJsonText(const std::string& name, const std::string& text,
                           const JsonLimits& limits) {
  if (text.size() > limits.max_bytes) {
    return InvalidArgument(name + ": " + std::to_string(text.size()) + " bytes is more than the " +
                           std::to_string(limits.max_bytes) + " bytes a file may have");
  }
  if (const size_t at = TooDeepAt(text, limits.max_depth); at != std::string::npos) {
    return InvalidArgument(name + ":" + Position(text, at) + ": nested deeper than " +
                           std::to_string(limits.max_depth) + " levels; expected a flatter value");
  }
  // Every object's keys, to refuse one given twice.
  std::vector<std::set<std::string>> keys;
  std::string duplicate;
  const json::parser_callback_t check = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) {
      keys.emplace_back();
    } else if (event == json::parse_event_t::object_end) {
      if (!keys.empty()) keys.pop_back();
    } else if (event == json::parse_event_t::key && !keys.empty() && duplicate.empty()) {
      const std::string key = parsed.get<std::string>();
      if (!keys.back().insert(key).second) duplicate = key;
    }
    return true;
  };
  try {
    json j = json::parse(text, check);
    if (!duplicate.empty()) {
      return InvalidArgument(name + ": key " + Quoted(duplicate) +
                             " is given twice in one object; give each key once");
    }
    return j;
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    const auto pos = what.find("syntax error");
    if (pos != std::string::npos) what = what.substr(pos);
    return InvalidArgument(name + ":" + Position(text, e.byte > 0 ? e.byte - 1 : 0) +
                           ": malformed JSON (" + what + ")");
  } catch (const json::out_of_range& e) {
    return InvalidArgument(name + ": a number is out of range (" + std::string(e.what()) +
                           "); expected a finite number");
  } catch (const json::exception& e) {
    return InvalidArgument(name + ": cannot read the JSON (" + std::string(e.what()) + ")");
  }
}

Result<json> ReadJsonFile(const std::string& path, const std::string& what,
                          const JsonLimits& limits) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return NotFound(path + ": no such " + what);
  if (S_ISDIR(st.st_mode)) return InvalidArgument(path + ": is a directory; expected a " + what);
  if (!S_ISREG(st.st_mode))
    return InvalidArgument(path + ": is not a regular file; expected a " + what);
  if (static_cast<uint64_t>(st.st_size) > limits.max_bytes) {
    return InvalidArgument(path + ": " + std::to_string(st.st_size) + " bytes is more than the " +
                           std::to_string(limits.max_bytes) + " bytes a " + what + " may have");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return IoError(path + ": cannot read the " + what + " (no permission to read it?)");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseJsonText(path, text.str(), limits);
}

std::string Shown(const json& value, size_t max_chars) {
  std::string s = value.dump(-1, ' ', false, json::error_handler_t::replace);
  if (s.size() > max_chars) s = s.substr(0, max_chars) + "...";
  return s;
}

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string ClosestName(const std::string& got, const std::vector<std::string>& names) {
  std::string best;
  size_t best_d = SIZE_MAX;
  for (const std::string& n : names) {
    const size_t d = EditDistance(got, n);
    if (d < best_d) best_d = d, best = n;
  }
  if (best.empty() || best_d > std::max<size_t>(2, best.size() / 4)) return "";
  return best;
}

std::string DidYouMean(const std::string& got, const std::vector<std::string>& names) {
  const std::string best = ClosestName(got, names);
  return best.empty() ? "" : " (did you mean " + Quoted(best) + "?)";
}

JsonPath JsonPath::At(const std::string& key) const {
  JsonPath p = *this;
  p.path_ += (path_.empty() ? "" : ".") + key;
  return p;
}

JsonPath JsonPath::At(size_t index) const {
  JsonPath p = *this;
  p.path_ += "[" + std::to_string(index) + "]";
  return p;
}

std::string JsonPath::text() const { return path_.empty() ? file_ : file_ + ": " + path_; }

Status JsonPath::Error(const std::string& what) const {
  return InvalidArgument(text() + ": " + what);
}

Status CheckKeys(const JsonPath& where, const json& j, const std::vector<std::string>& required,
                 const std::vector<std::string>& optional) {
  if (!j.is_object()) return where.Error(std::string("expected an object, got ") + j.type_name());
  for (const std::string& key : required) {
    if (!j.contains(key)) return where.Error("missing key " + Quoted(key));
  }
  std::vector<std::string> all = required;
  all.insert(all.end(), optional.begin(), optional.end());
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (std::find(all.begin(), all.end(), it.key()) == all.end()) {
      std::string known;
      for (size_t i = 0; i < all.size(); ++i) known += (i ? ", " : "") + all[i];
      return where.Error("unknown key " + Quoted(it.key()) + DidYouMean(it.key(), all) +
                         "; expected one of " + known);
    }
  }
  return Status::Ok();
}

Result<std::string> GetString(const JsonPath& where, const json& j, const char* key) {
  if (!j.contains(key)) return where.Error("missing key " + Quoted(key));
  const json& v = j[key];
  if (!v.is_string())
    return where.At(key).Error(std::string("expected a string, got ") + v.type_name());
  std::string s = v.get<std::string>();
  if (s.empty()) return where.At(key).Error("must not be empty");
  return s;
}

Result<double> GetNumber(const JsonPath& where, const json& j, const char* key, double min,
                         double max) {
  if (!j.contains(key)) return where.Error("missing key " + Quoted(key));
  const json& v = j[key];
  if (!v.is_number()) {
    return where.At(key).Error(std::string("expected a number, got ") + v.type_name() + " " +
                               Shown(v));
  }
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < min || x > max) {
    char range[96];
    std::snprintf(range, sizeof range, "[%g, %g]", min, max);
    return where.At(key).Error("expected a number in " + std::string(range) + ", got " + Shown(v));
  }
  return x;
}

}  // namespace aex
