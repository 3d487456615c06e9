// The service's configuration (`aexd serve --config FILE`, checked by `aexd check-config FILE`):
// a JSON object, every key optional, each refused with its key path and what was expected.
//
//   {"format": "aex-config/1",
//    "listen": "127.0.0.1:7707",        where the JSON-RPC server listens
//    "state_dir": "/var/lib/aexd",      the blackboard database, the token, exported files
//    "scene": "scenes/experiment-1.json",  the simulated workcell's scene
//    "rules_dir": "...", "plugin_dir": "...",
//    "token": "...",                    instead of the generated one (state_dir/token)
//    "force_calibration": "/var/lib/aexd/force-calibration.json",  the wrist's calibration
//                                       (aexd calibrate force --out), posted on each session
//    "limits": {"max_message_bytes": 1048576, "max_depth": 64, "idle_timeout_s": 300,
//               "read_timeout_s": 10, "max_connections": 64, "max_queued_messages": 1024}}
//
// Command-line options override the file. Values; thread-compatible.
#pragma once

#include <cstdint>
#include <string>

#include "base/status.h"

namespace aex::daemon {

struct ServiceLimits {
  int64_t max_message_bytes = 1 << 20;  // one request line, and one batch
  int max_depth = 64;                   // nesting of a request
  double idle_timeout_s = 300;          // a client that says nothing this long is closed
  double read_timeout_s = 10;           // a line begun must end within this
  int max_connections = 64;
  int max_queued_messages = 1024;  // per subscriber; past it the client is told and dropped
};

struct ServiceConfig {
  std::string listen_host = "127.0.0.1";
  int listen_port = 7707;
  std::string state_dir;
  std::string scene_path;
  std::string rules_dir;
  std::string plugin_dir;
  std::string token;                   // empty: generated at first start into state_dir/token
  std::string force_calibration_path;  // empty: the wrist uncalibrated
  ServiceLimits limits;
};

// "HOST:PORT" (an IPv4 or IPv6 address, or localhost; the port 0-65535, 0 for any free one).
Status ParseListen(const std::string& text, std::string* host, int* port);

// Reads the file into `config` (which holds the defaults). Errors name the file, the key and
// what was expected.
Status LoadConfig(const std::string& path, ServiceConfig* config);

// The whole configuration checked: a state directory and a scene given, a listen address beyond
// loopback only with a configured token, a force calibration file that reads.
Status CheckConfig(const ServiceConfig& config);

// True for 127.0.0.0/8, ::1 and "localhost".
bool IsLoopback(const std::string& host);

}  // namespace aex::daemon
