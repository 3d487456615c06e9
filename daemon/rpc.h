// JSON-RPC 2.0 (https://www.jsonrpc.org/specification) without a transport: one line of text in
// — a request, a notification or a batch of them — and the line to send back out (nothing for
// notifications alone). Methods are registered with whether they change anything; those need
// the caller to have given the token (method "auth") first.
//
// The standard errors: -32700 parse error, -32600 invalid request, -32601 method not found,
// -32602 invalid params, -32603 internal error; ours (docs/protocol.md): -32001 unauthorized,
// -32002 not found, -32003 refused (a precondition does not hold), -32004 unavailable (busy,
// or a sensor or the exploration is not there), -32005 too large.
//
// The dispatcher is immutable once built and safe to call from any number of threads; each
// caller passes its own CallContext.
#pragma once

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "base/json_file.h"
#include "base/status.h"

namespace aex::daemon {

namespace rpc {
inline constexpr int kParseError = -32700;
inline constexpr int kInvalidRequest = -32600;
inline constexpr int kMethodNotFound = -32601;
inline constexpr int kInvalidParams = -32602;
inline constexpr int kInternalError = -32603;
inline constexpr int kUnauthorized = -32001;
inline constexpr int kNotFound = -32002;
inline constexpr int kRefused = -32003;
inline constexpr int kUnavailable = -32004;
inline constexpr int kTooLarge = -32005;

// The JSON-RPC error code for a Status a method returned.
int CodeOf(const Status& status);
}  // namespace rpc

// Per connection.
struct CallContext {
  bool authorized = false;
  // A subscriber: every event of this session after this sequence number is sent to it (-1:
  // none). When the service moves to another session the subscriber is told and follows it
  // from its first event.
  int64_t subscribed_after = -1;
  int64_t subscribed_session = 0;
  std::string peer;  // "127.0.0.1:51234", for logs and for who did what
};

class RpcDispatcher {
 public:
  using Handler =
      std::function<Result<nlohmann::json>(const nlohmann::json& params, CallContext& context)>;

  // `mutating`: it changes something (needs the token). `params` is always an object (absent
  // params are {}); positional params are refused (-32602).
  void Add(const std::string& method, bool mutating, Handler handler);
  // A method whose handler gives its result as JSON text already (one it keeps, say), put into
  // the response as it is. The text must be one JSON value.
  using TextHandler =
      std::function<Result<std::string>(const nlohmann::json& params, CallContext& context)>;
  void AddText(const std::string& method, bool mutating, TextHandler handler);
  // Answers "auth" {"token": ...}: sets the context authorized when it matches.
  void SetToken(std::string token) { token_ = std::move(token); }

  // One line in; the reply line out ("" when every call was a notification).
  std::string HandleLine(const std::string& line, CallContext& context,
                         const JsonLimits& limits) const;

  // An error response for a message that could not be read at all (too large, never ended).
  static std::string ErrorLine(int code, const std::string& message);

  std::vector<std::string> methods() const;

 private:
  struct Method {
    bool mutating = false;
    Handler handler;
    TextHandler text_handler;  // instead of `handler`
  };
  // The response to one request object, as text; "" for a notification.
  std::string Call(const nlohmann::json& request, CallContext& context) const;

  std::map<std::string, Method> methods_;
  std::string token_;
};

}  // namespace aex::daemon
