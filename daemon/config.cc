#include "daemon/config.h"

#include <arpa/inet.h>

#include <cmath>

#include "base/json_file.h"
#include "daemon/explore.h"

namespace aex::daemon {

namespace {

using nlohmann::json;

bool IsAddress(const std::string& host) {
  unsigned char buf[16];
  return inet_pton(AF_INET, host.c_str(), buf) == 1 || inet_pton(AF_INET6, host.c_str(), buf) == 1;
}

Status ReadString(const JsonPath& where, const json& j, const char* key, std::string* out) {
  if (!j.contains(key)) return Status::Ok();
  Result<std::string> s = GetString(where, j, key);
  if (!s.ok()) return s.status();
  *out = *s;
  return Status::Ok();
}

template <typename T>
Status ReadNumber(const JsonPath& where, const json& j, const char* key, double min, double max,
                  bool integer, T* out) {
  if (!j.contains(key)) return Status::Ok();
  Result<double> v = GetNumber(where, j, key, min, max);
  if (!v.ok()) return v.status();
  if (integer && *v != std::floor(*v))
    return where.At(key).Error("expected an integer, got " + Shown(j[key]));
  *out = static_cast<T>(*v);
  return Status::Ok();
}

}  // namespace

bool IsLoopback(const std::string& host) {
  if (host == "localhost" || host == "::1") return true;
  in_addr a;
  if (inet_pton(AF_INET, host.c_str(), &a) != 1) return false;
  return (ntohl(a.s_addr) >> 24) == 127;
}

Status ParseListen(const std::string& text, std::string* host, int* port) {
  const size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    return InvalidArgument("listen address '" + text +
                           "': expected HOST:PORT, for example 127.0.0.1:7707");
  }
  std::string h = text.substr(0, colon);
  if (h.size() > 2 && h.front() == '[' && h.back() == ']') h = h.substr(1, h.size() - 2);
  if (h != "localhost" && !IsAddress(h)) {
    return InvalidArgument("listen address '" + text + "': '" + h +
                           "' is not an IP address; expected one (or localhost)");
  }
  const std::string p = text.substr(colon + 1);
  if (p.find_first_not_of("0123456789") != std::string::npos || p.size() > 5 ||
      std::stoi(p) > 65535) {
    return InvalidArgument("listen address '" + text + "': the port '" + p +
                           "' is not a number from 0 to 65535");
  }
  *host = h == "localhost" ? "127.0.0.1" : h;
  *port = std::stoi(p);
  return Status::Ok();
}

Status LoadConfig(const std::string& path, ServiceConfig* config) {
  Result<json> j = ReadJsonFile(path, "configuration file");
  if (!j.ok()) return j.status();
  const JsonPath root(path);
  AEX_RETURN_IF_ERROR(CheckKeys(root, *j, {},
                                {"format", "listen", "state_dir", "scene", "rules_dir",
                                 "plugin_dir", "token", "force_calibration", "limits"}));
  if (j->contains("format") && (*j)["format"] != "aex-config/1") {
    return root.At("format").Error("expected \"aex-config/1\", got " + Shown((*j)["format"]));
  }
  if (j->contains("listen")) {
    Result<std::string> listen = GetString(root, *j, "listen");
    if (!listen.ok()) return listen.status();
    if (Status s = ParseListen(*listen, &config->listen_host, &config->listen_port); !s.ok()) {
      return root.At("listen").Error(s.message());
    }
  }
  AEX_RETURN_IF_ERROR(ReadString(root, *j, "state_dir", &config->state_dir));
  AEX_RETURN_IF_ERROR(ReadString(root, *j, "scene", &config->scene_path));
  AEX_RETURN_IF_ERROR(ReadString(root, *j, "rules_dir", &config->rules_dir));
  AEX_RETURN_IF_ERROR(ReadString(root, *j, "plugin_dir", &config->plugin_dir));
  AEX_RETURN_IF_ERROR(ReadString(root, *j, "token", &config->token));
  AEX_RETURN_IF_ERROR(ReadString(root, *j, "force_calibration", &config->force_calibration_path));
  if (j->contains("token") && config->token.size() < 16) {
    return root.At("token").Error("a token of " + std::to_string(config->token.size()) +
                                  " characters is too easy to guess; expected 16 or more");
  }
  if (j->contains("limits")) {
    const JsonPath at = root.At("limits");
    const json& l = (*j)["limits"];
    AEX_RETURN_IF_ERROR(CheckKeys(at, l, {},
                                  {"max_message_bytes", "max_depth", "idle_timeout_s",
                                   "read_timeout_s", "max_connections", "max_queued_messages"}));
    ServiceLimits& x = config->limits;
    AEX_RETURN_IF_ERROR(
        ReadNumber(at, l, "max_message_bytes", 1024, 64 << 20, true, &x.max_message_bytes));
    AEX_RETURN_IF_ERROR(ReadNumber(at, l, "max_depth", 4, 256, true, &x.max_depth));
    AEX_RETURN_IF_ERROR(ReadNumber(at, l, "idle_timeout_s", 1, 86400, false, &x.idle_timeout_s));
    AEX_RETURN_IF_ERROR(ReadNumber(at, l, "read_timeout_s", 0.1, 3600, false, &x.read_timeout_s));
    AEX_RETURN_IF_ERROR(ReadNumber(at, l, "max_connections", 1, 10000, true, &x.max_connections));
    AEX_RETURN_IF_ERROR(
        ReadNumber(at, l, "max_queued_messages", 16, 1 << 20, true, &x.max_queued_messages));
  }
  return Status::Ok();
}

Status CheckConfig(const ServiceConfig& c) {
  if (c.state_dir.empty())
    return InvalidArgument("no state directory: give --state-dir or 'state_dir'");
  if (c.scene_path.empty()) {
    return InvalidArgument("no workcell: give the simulated cell's scene with --scene or 'scene'");
  }
  if (!c.force_calibration_path.empty()) {
    Result<std::string> calibration = ReadForceCalibration(c.force_calibration_path);
    if (!calibration.ok()) return calibration.status();
  }
  if (!IsLoopback(c.listen_host) && c.token.empty()) {
    return InvalidArgument(
        "listening on " + c.listen_host +
        " (beyond loopback) needs a configured token ('token' in the configuration); "
        "refusing to start without one");
  }
  return Status::Ok();
}

}  // namespace aex::daemon
