// aex: the operator's command-line client of aexd (docs/protocol.md). Human tables by default,
// --json for scripts. Exit codes: 0 ok, 1 the daemon answered with an error, 2 usage, 3 cannot
// connect (or the connection broke).
#include <CLI/CLI.hpp>
#include <boost/asio.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "base/base64.h"

namespace {

namespace asio = boost::asio;
using asio::ip::tcp;
using nlohmann::json;

constexpr int kOk = 0, kRemoteError = 1, kUsage = 2, kCannotConnect = 3;

// One connection; a call sends a request line and reads the answer line.
class Client {
 public:
  bool Connect(const std::string& where, std::string* error) {
    const size_t colon = where.rfind(':');
    if (colon == std::string::npos) {
      *error = "--connect " + where + ": expected HOST:PORT";
      return false;
    }
    boost::system::error_code ec;
    tcp::resolver resolver(io_);
    auto endpoints = resolver.resolve(where.substr(0, colon), where.substr(colon + 1), ec);
    if (!ec) asio::connect(socket_, endpoints, ec);
    if (ec) {
      *error = "cannot connect to aexd at " + where + ": " + ec.message() +
               " (is it running? see deploy/README.md)";
      return false;
    }
    return true;
  }

  // The next line the daemon sends (a notification while subscribed), or nullopt when the
  // connection broke.
  std::optional<json> Next(std::string* error) {
    boost::system::error_code ec;
    asio::read_until(socket_, buffer_, '\n', ec);
    if (ec) {
      *error = "the connection to aexd broke: " + ec.message();
      return std::nullopt;
    }
    std::istream in(&buffer_);
    std::string line;
    std::getline(in, line);
    json j = json::parse(line, nullptr, false);
    if (j.is_discarded()) {
      *error = "aexd sent something that is not JSON";
      return std::nullopt;
    }
    return j;
  }

  // The response object, or nullopt when the connection broke.
  std::optional<json> Call(const std::string& method, json params, std::string* error) {
    const json request = {
        {"jsonrpc", "2.0"}, {"method", method}, {"params", std::move(params)}, {"id", ++id_}};
    const std::string line = request.dump() + "\n";
    boost::system::error_code ec;
    asio::write(socket_, asio::buffer(line), ec);
    if (ec) {
      *error = "the connection to aexd broke: " + ec.message();
      return std::nullopt;
    }
    return Next(error);
  }

 private:
  asio::io_context io_;
  tcp::socket socket_{io_};
  asio::streambuf buffer_;
  int id_ = 0;
};

std::string Cell(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "-";
  if (v.is_number_float()) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v.get<double>());
    return b;
  }
  return v.dump();
}

void Table(const std::vector<std::string>& header,
           const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> width(header.size());
  for (size_t c = 0; c < header.size(); ++c) width[c] = header[c].size();
  for (const auto& r : rows) {
    for (size_t c = 0; c < r.size() && c < width.size(); ++c)
      width[c] = std::max(width[c], r[c].size());
  }
  const auto print = [&](const std::vector<std::string>& r) {
    for (size_t c = 0; c < r.size(); ++c) {
      std::cout << r[c] << (c + 1 < r.size() ? std::string(width[c] - r[c].size() + 2, ' ') : "");
    }
    std::cout << "\n";
  };
  print(header);
  for (const auto& r : rows) print(r);
}

void Human(const std::string& command, const json& result) {
  if (command == "objects") {
    std::vector<std::vector<std::string>> rows;
    for (const json& o : result) {
      const json f = o.value("features", json());
      rows.push_back(
          {Cell(o["id"]), Cell(o["label"]), Cell(o["category"]),
           f.is_object() ? Cell(f["surfaces"]) : "-", f.is_object() ? Cell(f["vertices"]) : "-",
           f.is_object() ? Cell(f["edges"]) : "-", f.is_object() ? Cell(f["parallel_pairs"]) : "-",
           Cell(o["surfaces_sensed"]), Cell(o["surfaces_verified"])});
    }
    Table({"ID", "LABEL", "CATEGORY", "SURFACES", "VERTICES", "EDGES", "PARALLEL", "SENSED",
           "VERIFIED"},
          rows);
  } else if (command == "agenda") {
    std::vector<std::vector<std::string>> rows;
    int n = 0;
    for (const json& a : result["activations"]) {
      std::string why;
      for (const json& c : a["contributions"])
        why += (why.empty() ? "" : "; ") + Cell(c["source"]) + " " + Cell(c["value"]);
      rows.push_back({std::to_string(++n), Cell(a["knowledge_source"]), Cell(a["target"]),
                      Cell(a["rating"]), Cell(a["descriptor"]), why});
    }
    Table({"#", "KNOWLEDGE SOURCE", "TARGET", "RATING", "FOR", "WHY"}, rows);
    std::cout << result["excluded"].size() << " left out (aex --json agenda says why)\n";
  } else if (command == "sessions" && result.is_array()) {
    std::vector<std::vector<std::string>> rows;
    for (const json& s : result) {
      rows.push_back({s["current"].get<bool>() ? "*" + Cell(s["session"]) : Cell(s["session"]),
                      Cell(s["name"]), Cell(s["actions"]), Cell(s["stop_reason"]), Cell(s["db"])});
    }
    Table({"SESSION", "NAME", "ACTIONS", "STOPPED", "DATABASE"}, rows);
  } else if (command == "status" || command == "sessions") {
    std::cout << "session " << Cell(result["session"]) << " \"" << Cell(result["name"]) << "\" ("
              << Cell(result["scene"]) << "), mode " << Cell(result["mode"])
              << (result["running"].get<bool>() ? ", running" : "")
              << (result["paused"].get<bool>() ? ", paused" : "") << "\n"
              << result["actions"] << " actions, " << result["objects"] << " objects, last event "
              << result["last_seq"] << "\n";
    if (!Cell(result["stop_reason"]).empty())
      std::cout << "stopped: " << Cell(result["stop_reason"]) << "\n";
    std::vector<std::vector<std::string>> rows;
    for (auto it = result["sensors"].begin(); it != result["sensors"].end(); ++it) {
      rows.push_back({it.key(), (*it)["usable"].get<bool>() ? "yes" : "no", Cell((*it)["health"]),
                      Cell((*it)["runs"]), Cell((*it)["reason"])});
    }
    Table({"SENSOR", "USABLE", "HEALTH", "RUNS", "WHY NOT"}, rows);
  } else if (command == "step") {
    std::cout << Cell(result["kind"]);
    if (result.contains("activation")) {
      std::cout << ": " << Cell(result["activation"]["knowledge_source"]) << " on "
                << Cell(result["activation"]["target"]);
    }
    if (result.value("failed", false))
      std::cout << " failed (" << Cell(result["failure"]) << "): " << Cell(result["reason"]);
    if (result.contains("why")) std::cout << " (" << Cell(result["why"]) << ")";
    if (result.contains("stop_reason")) std::cout << ": " << Cell(result["stop_reason"]);
    std::cout << "\n";
  } else if (result.is_object() && result.contains("text") && result.size() <= 3) {
    std::cout << result["text"].get<std::string>();
  } else {
    std::cout << result.dump(2) << "\n";
  }
}

// Each object's progress in a line: the model's counts, surfaces sensed and verified.
std::string Progress(const json& objects) {
  std::string out;
  for (const json& o : objects) {
    const json f = o.value("features", json());
    out += (out.empty() ? "" : "  |  ") + Cell(o["label"]) + " " + Cell(o["category"]) + ": ";
    out += f.is_object() ? Cell(f["surfaces"]) + " surfaces " + Cell(f["vertices"]) + " vertices"
                         : std::string("no model");
    out += ", " + Cell(o["surfaces_sensed"]) + " sensed, " + Cell(o["surfaces_verified"]) +
           " verified";
  }
  return out;
}

// Subscribes and prints every event from `since`; after each finished action, the objects'
// progress (asked on a second connection).
int Watch(Client& client, const std::string& connect, int64_t session, int64_t since, int64_t count,
          bool as_json) {
  std::string error;
  Client queries;
  if (!queries.Connect(connect, &error)) {
    std::cerr << "aex: " << error << "\n";
    return kCannotConnect;
  }
  if (since < 0) {
    std::optional<json> now = queries.Call("events.since", {{"seq", 0}, {"max", 1}}, &error);
    if (!now) return kCannotConnect;
    since = (*now)["result"]["last_seq"];
  }
  std::optional<json> r = client.Call("subscribe", {{"seq", since}, {"session", session}}, &error);
  if (!r || r->contains("error")) {
    std::cerr << "aex: " << (r ? (*r)["error"]["message"].get<std::string>() : error) << "\n";
    return r ? kRemoteError : kCannotConnect;
  }
  for (int64_t n = 0; count == 0 || n < count; ++n) {
    std::optional<json> m = client.Next(&error);
    if (!m) {
      std::cerr << "aex: " << error << "\n";
      return kCannotConnect;
    }
    if (m->value("method", "") == "dropped") {
      std::cerr << "aex: the daemon dropped this watch: "
                << (*m)["params"]["reason"].get<std::string>() << "; watch again with --since "
                << (*m)["params"]["last_seq_sent"] << "\n";
      return kRemoteError;
    }
    const json& e = (*m)["params"];
    if (m->value("method", "") == "session") {
      // The daemon moved to another session; its events follow from its first (not counted).
      if (as_json) {
        std::cout << m->dump() << std::endl;
      } else {
        std::cout << "-- session " << Cell(e["session"]) << " (left " << Cell(e["previous"]) << ")"
                  << std::endl;
      }
      --n;
      continue;
    }
    if (as_json) {
      std::cout << e.dump() << std::endl;
      continue;
    }
    std::cout << Cell(e["seq"]) << "  " << Cell(e["kind"]) << " " << Cell(e["subject"])
              << std::endl;
    if (e["kind"] == "action_finished") {
      std::optional<json> objects = queries.Call("objects", json::object(), &error);
      if (objects && objects->contains("result") && !(*objects)["result"].empty()) {
        std::cout << "      " << Progress((*objects)["result"]) << std::endl;
      }
    }
  }
  return kOk;
}

// The reference's closed loop: the operator sees the agenda with costs and why, and picks the
// next step, lets the rules pick one, or lets them run to the end.
int Operate(Client& client, const std::string& who) {
  std::string error;
  const auto call = [&](const std::string& method, json params) -> std::optional<json> {
    std::optional<json> r = client.Call(method, std::move(params), &error);
    if (!r) return std::nullopt;
    if (r->contains("error")) {
      std::cout << "  refused: " << (*r)["error"].value("message", std::string()) << "\n";
      return json();
    }
    return (*r)["result"];
  };
  if (!call("control.mode", {{"mode", "operator"}, {"who", who}, {"why", "aex operate"}}))
    return kCannotConnect;
  while (true) {
    std::optional<json> agenda = call("agenda", json::object());
    if (!agenda) return kCannotConnect;
    if (agenda->is_null() || (*agenda)["activations"].empty()) {
      std::cout << "nothing is left on the agenda.\n";
      return kOk;
    }
    Human("agenda", *agenda);
    std::cout << "[N] run entry N   [Enter] the rules pick one   [r] the rules run to the end   "
                 "[q] quit\n> "
              << std::flush;
    std::string line;
    if (!std::getline(std::cin, line) || line == "q") return kOk;
    std::optional<json> step;
    if (line == "r") {
      if (!call("control.run", {{"who", who}, {"why", "aex operate: the rules run to the end"}}))
        return kCannotConnect;
      for (int i = 0; i < 6000; ++i) {
        std::optional<json> status = call("status", json::object());
        if (!status) return kCannotConnect;
        if (!(*status)["stop_reason"].get<std::string>().empty()) {
          std::cout << "stopped: " << (*status)["stop_reason"].get<std::string>() << "\n";
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      std::optional<json> objects = call("objects", json::object());
      if (objects && !objects->is_null()) Human("objects", *objects);
      return kOk;
    }
    if (line.empty()) {
      call("control.mode",
           {{"mode", "step"}, {"who", who}, {"why", "aex operate: the rules pick one"}});
      step = call("control.step", json::object());
      call("control.mode", {{"mode", "operator"}, {"who", who}, {"why", "aex operate"}});
    } else {
      const int n = std::atoi(line.c_str());
      const json& list = (*agenda)["activations"];
      if (n < 1 || n > static_cast<int>(list.size())) {
        std::cout << "  " << line << " is not an entry of the agenda (1 to " << list.size()
                  << ")\n";
        continue;
      }
      std::cout << "why? " << std::flush;
      std::string why;
      if (!std::getline(std::cin, why)) return kOk;
      const json& a = list[n - 1];
      call("control.choose", {{"knowledge_source", a["knowledge_source"]},
                              {"target", a["target"]},
                              {"who", who},
                              {"why", why.empty() ? "chosen in aex operate" : why}});
      step = call("control.step", json::object());
    }
    if (!step) return kCannotConnect;
    if (!step->is_null()) Human("step", *step);
  }
}

std::string DefaultTokenFile() {
  if (const char* env = std::getenv("AEX_TOKEN_FILE")) return env;
  return "/var/lib/aexd/token";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"aex: the operator's client of aexd"};
  app.require_subcommand(1);
  std::string connect = "127.0.0.1:7707", token_file = DefaultTokenFile();
  bool as_json = false;
  app.add_option("--connect", connect, "HOST:PORT of aexd")->capture_default_str();
  app.add_option("--token-file", token_file, "the token, for commands that change anything")
      ->capture_default_str();
  app.add_flag("--json", as_json, "print the daemon's JSON answer");
  app.fallthrough();

  std::string method;
  json params = json::object();
  const auto plain = [&](const char* name, const char* rpc, const char* about) {
    app.add_subcommand(name, about)->callback([&method, rpc] { method = rpc; });
  };
  plain("status", "status", "the exploration, its mode and the sensors");
  plain("version", "version", "the daemon's version and protocol");
  std::string who = std::getenv("USER") ? std::getenv("USER") : "operator", why;
  std::string session_name;
  int64_t session_number = 0;
  auto* sessions = app.add_subcommand("sessions", "the sessions (explorations) of the daemon");
  auto* create = sessions->add_subcommand("create", "start a new exploration and work on it");
  create->add_option("name", session_name, "a name for it");
  create->add_option("--why", why, "why");
  auto* resume = sessions->add_subcommand("resume", "work on an earlier session again");
  resume->add_option("session", session_number, "its number in `aex sessions`")->required();
  resume->add_option("--why", why, "why");
  sessions->callback([&] {
    if (create->parsed()) {
      method = "sessions.create", params = {{"name", session_name}, {"who", who}, {"why", why}};
    } else if (resume->parsed()) {
      method = "sessions.resume",
      params = {{"session", session_number}, {"who", who}, {"why", why}};
    } else {
      method = "sessions.list";
    }
  });
  plain("objects", "objects", "each object's features, surfaces sensed and verified");
  plain("agenda", "agenda", "what could run next, rated, with why");
  plain("step", "control.step",
        "run the next step (the data integration, the operator's choice or the best)");
  plain("report", "report", "the report of the session (docs/report-format.md)");
  plain("overrides", "overrides.list", "every operator override, with who and why");
  plain("sensors", "sensors.list", "the sensors with their health");
  auto* run = app.add_subcommand("run", "run steps until the exploration stops (auto mode)");
  run->add_option("--why", why, "why");
  run->callback([&] { method = "control.run", params = {{"who", who}, {"why", why}}; });
  auto* pause = app.add_subcommand("pause", "pause after the running step");
  pause->add_option("--why", why, "why");
  pause->callback([&] { method = "control.pause", params = {{"who", who}, {"why", why}}; });
  auto* abort = app.add_subcommand("abort", "stop the arm and the running action now");
  abort->add_option("--why", why, "why");
  abort->callback([&] { method = "control.abort", params = {{"who", who}, {"why", why}}; });
  std::string mode;
  auto* mode_cmd = app.add_subcommand("mode", "auto, operator or step");
  mode_cmd->add_option("mode", mode, "auto, operator or step")->required();
  mode_cmd->callback([&] {
    method = "control.mode", params = {{"mode", mode}, {"who", who}, {"why", why}};
  });
  int choice = 0;
  auto* choose = app.add_subcommand("choose", "run agenda entry N next");
  choose->add_option("n", choice, "the entry's number in `aex agenda`")->required();
  choose->add_option("--why", why, "why it comes next")->required();
  int64_t id = 0;
  auto* show = app.add_subcommand("show", "one entity with its descriptors and their history");
  show->add_option("id", id, "entity id")->required();
  show->callback([&] { method = "entity.get", params = {{"id", id}}; });
  std::string format = "obj", out_file;
  auto* model = app.add_subcommand("model", "an object's model as OBJ, PLY or STL");
  model->add_option("id", id, "object id")->required();
  model->add_option("--format", format, "obj, ply or stl")->capture_default_str();
  model->add_option("-o", out_file, "write it to this file (default: standard output)");
  model->callback([&] { method = "model.export", params = {{"object", id}, {"format", format}}; });
  auto* picture = app.add_subcommand("picture", "an object's model as a PNG picture");
  picture->add_option("id", id, "object id")->required();
  picture->add_option("-o", out_file, "the PNG file")->required();
  picture->callback([&] { method = "model.picture", params = {{"object", id}}; });
  std::string sensor_action, sensor_name;
  auto* sensor = app.add_subcommand("sensor", "enable or disable a sensor");
  sensor->add_option("action", sensor_action, "enable or disable")
      ->required()
      ->check(CLI::IsMember({"enable", "disable"}));
  sensor->add_option("name", sensor_name, "vision, range, force or tactile")->required();
  sensor->add_option("--why", why, "why");
  sensor->callback([&] {
    method = "sensors." + sensor_action;
    params = {{"sensor", sensor_name}, {"who", who}, {"why", why}};
  });
  double factor = 1;
  auto* prefer = app.add_subcommand("prefer", "weigh a sensor's ratings (below 1 prefers it)");
  prefer->add_option("name", sensor_name, "vision, range, force or tactile")->required();
  prefer->add_option("factor", factor, "the factor (> 0)")->required();
  prefer->add_option("--why", why, "why");
  prefer->callback([&] {
    method = "sensors.prefer";
    params = {{"sensor", sensor_name}, {"factor", factor}, {"who", who}, {"why", why}};
  });
  std::string source_action, source_name;
  auto* source = app.add_subcommand("source", "enable or disable a knowledge source");
  source->add_option("action", source_action, "enable or disable")
      ->required()
      ->check(CLI::IsMember({"enable", "disable"}));
  source->add_option("name", source_name, "a knowledge source, as `aex agenda` names it")
      ->required();
  source->add_option("--why", why, "why");
  source->callback([&] {
    method = "sources." + source_action;
    params = {{"knowledge_source", source_name}, {"who", who}, {"why", why}};
  });
  std::string rule_name;
  auto* weight = app.add_subcommand(
      "weight", "give a scheduling rule another factor (lifts an excluding rule's exclusion)");
  weight->add_option("rule", rule_name, "a rule of rules/scheduling.json")->required();
  weight->add_option("factor", factor, "the factor (> 0)")->required();
  weight->add_option("--why", why, "why")->required();
  weight->callback([&] {
    method = "rules.weight";
    params = {{"rule", rule_name}, {"factor", factor}, {"who", who}, {"why", why}};
  });
  int64_t since = -1, count = 0;
  auto* watch = app.add_subcommand("watch", "follow the events live, with each object's progress");
  int64_t watch_session = 0;
  watch->add_option("--since", since, "the last sequence number seen (default: from now on)");
  watch->add_option("--session", watch_session,
                    "the session of --since (default: the current one); if the daemon has "
                    "moved to another since, its events follow from the first");
  watch->add_option("--count", count, "stop after this many events (default: never)");
  watch->callback([&] { method = "subscribe"; });
  auto* operate =
      app.add_subcommand("operate", "pick each step from the agenda, or let the rules run");
  operate->callback([&] { method = "operate"; });
  std::string raw_method, raw_params = "{}";
  auto* call = app.add_subcommand("call", "any method of docs/protocol.md with JSON params");
  call->add_option("method", raw_method, "method")->required();
  call->add_option("params", raw_params, "params as a JSON object");
  call->callback([&] { method = raw_method; });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kOk : kUsage;
  }
  if (method == raw_method && !raw_method.empty()) {
    params = json::parse(raw_params, nullptr, false);
    if (params.is_discarded() || !params.is_object()) {
      std::cerr << "aex: call: params must be a JSON object, got " << raw_params << "\n";
      return kUsage;
    }
  }

  Client client;
  std::string error;
  if (!client.Connect(connect, &error)) {
    std::cerr << "aex: " << error << "\n";
    return kCannotConnect;
  }
  if (std::ifstream in(token_file); in) {
    std::string token;
    std::getline(in, token);
    if (!token.empty()) {
      std::optional<json> r = client.Call("auth", {{"token", token}}, &error);
      if (!r) {
        std::cerr << "aex: " << error << "\n";
        return kCannotConnect;
      }
    }
  }
  if (app.got_subcommand("choose")) {
    // The operator picks by the number the agenda showed.
    std::optional<json> agenda = client.Call("agenda", json::object(), &error);
    if (!agenda || agenda->contains("error")) {
      std::cerr << "aex: " << (agenda ? (*agenda)["error"]["message"].get<std::string>() : error)
                << "\n";
      return agenda ? kRemoteError : kCannotConnect;
    }
    const json& list = (*agenda)["result"]["activations"];
    if (choice < 1 || choice > static_cast<int>(list.size())) {
      std::cerr << "aex: choose: entry " << choice << " is not on the agenda (it has "
                << list.size() << ")\n";
      return kUsage;
    }
    const json& a = list[choice - 1];
    method = "control.choose";
    params = {{"knowledge_source", a["knowledge_source"]},
              {"target", a["target"]},
              {"who", who},
              {"why", why}};
  }
  if (app.got_subcommand("operate")) return Operate(client, who);
  if (app.got_subcommand("watch"))
    return Watch(client, connect, watch_session, since, count, as_json);
  std::optional<json> reply = client.Call(method, params, &error);
  if (!reply) {
    std::cerr << "aex: " << error << "\n";
    return kCannotConnect;
  }
  if (reply->contains("error")) {
    const json& e = (*reply)["error"];
    if (as_json) {
      std::cout << e.dump(2) << "\n";
    } else {
      std::cerr << "aex: " << e.value("message", std::string("error")) << " (" << e.value("code", 0)
                << ")\n";
    }
    return kRemoteError;
  }
  const json& result = (*reply)["result"];
  if (!out_file.empty() && result.contains("png_base64")) {
    const std::vector<uint8_t> png = aex::DecodeBase64(result["png_base64"].get<std::string>());
    std::ofstream out(out_file, std::ios::binary);
    out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    if (!out) {
      std::cerr << "aex: cannot write " << out_file << "\n";
      return kUsage;
    }
    std::cerr << "written to " << out_file << "\n";
    return kOk;
  }
  if (!out_file.empty() && result.contains("text")) {
    std::ofstream out(out_file);
    out << result["text"].get<std::string>();
    if (!out) {
      std::cerr << "aex: cannot write " << out_file << "\n";
      return kUsage;
    }
    std::cerr << "written to " << out_file << "\n";
    return kOk;
  }
  if (as_json) {
    std::cout << result.dump(2) << "\n";
  } else {
    std::string command;
    for (const CLI::App* s : app.get_subcommands()) command = s->get_name();
    Human(command, result);
  }
  return kOk;
}
