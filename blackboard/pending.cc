#include "blackboard/pending.h"

#include <cinttypes>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace aex::blackboard {

namespace {

using nlohmann::json;

constexpr std::string_view kMagic = "aex-pending 1 ";

uint64_t Fnv1a(std::string_view bytes) {
  uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

std::string EncodePending(const Pending& pending) {
  json actions = json::array(), decisions = json::array();
  for (const Action& a : pending.actions) {
    actions.push_back({{"id", a.id},
                       {"seq", a.seq},
                       {"session", a.session},
                       {"knowledge_source", a.knowledge_source},
                       {"sensor", a.sensor},
                       {"target", a.target},
                       {"started_at", a.started_at}});
  }
  for (const Decision& d : pending.decisions) {
    decisions.push_back({{"id", d.id},
                         {"seq", d.seq},
                         {"session", d.session},
                         {"decided_at", d.decided_at},
                         {"chooser", d.chooser},
                         {"knowledge_source", d.knowledge_source},
                         {"target", d.target},
                         {"action", d.action},
                         {"explanation_json", d.explanation_json}});
  }
  // Invalid UTF-8 in a name is written as U+FFFD rather than refused: the record only has to
  // bring the rows back, and the database gets the original text from memory.
  const std::string body = json{{"actions", actions}, {"decisions", decisions}}.dump(
      -1, ' ', false, json::error_handler_t::replace);
  char header[64];
  std::snprintf(header, sizeof header, "%.*s%zu %016" PRIx64 "\n", static_cast<int>(kMagic.size()),
                kMagic.data(), body.size(), Fnv1a(body));
  return header + body;
}

std::optional<Pending> DecodePending(std::string_view text) {
  if (text.substr(0, kMagic.size()) != kMagic) return std::nullopt;
  const size_t eol = text.find('\n');
  if (eol == std::string_view::npos) return std::nullopt;
  const std::string header(text.substr(kMagic.size(), eol - kMagic.size()));
  size_t bytes = 0;
  uint64_t hash = 0;
  char end = 0;
  if (std::sscanf(header.c_str(), "%zu %" SCNx64 "%c", &bytes, &hash, &end) != 2) {
    return std::nullopt;
  }
  const std::string_view body = text.substr(eol + 1);
  if (body.size() < bytes || Fnv1a(body.substr(0, bytes)) != hash) return std::nullopt;
  const json j = json::parse(body.substr(0, bytes), nullptr, false);
  if (!j.is_object() || !j.contains("actions") || !j.contains("decisions") ||
      !j["actions"].is_array() || !j["decisions"].is_array()) {
    return std::nullopt;
  }
  Pending out;
  try {
    for (const json& a : j["actions"]) {
      Action x;
      x.id = a.at("id").get<ActionId>();
      x.seq = a.at("seq").get<Seq>();
      x.session = a.at("session").get<SessionId>();
      x.knowledge_source = a.at("knowledge_source").get<std::string>();
      x.sensor = a.at("sensor").get<std::string>();
      x.target = a.at("target").get<EntityId>();
      x.started_at = a.at("started_at").get<double>();
      x.state = ActionState::kRunning;
      out.actions.push_back(std::move(x));
    }
    for (const json& d : j["decisions"]) {
      Decision x;
      x.id = d.at("id").get<DecisionId>();
      x.seq = d.at("seq").get<Seq>();
      x.session = d.at("session").get<SessionId>();
      x.decided_at = d.at("decided_at").get<double>();
      x.chooser = d.at("chooser").get<std::string>();
      x.knowledge_source = d.at("knowledge_source").get<std::string>();
      x.target = d.at("target").get<EntityId>();
      x.action = d.at("action").get<ActionId>();
      x.explanation_json = d.at("explanation_json").get<std::string>();
      out.decisions.push_back(std::move(x));
    }
  } catch (const json::exception&) {
    return std::nullopt;  // a field missing or of another type: not a record of ours
  }
  return out;
}

}  // namespace aex::blackboard
