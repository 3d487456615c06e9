#include "daemon/rpc.h"

namespace aex::daemon {

namespace {

using nlohmann::json;

std::string Text(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

json Error(const json& id, int code, const std::string& message) {
  return {{"jsonrpc", "2.0"}, {"error", {{"code", code}, {"message", message}}}, {"id", id}};
}

// Constant-time comparison, so that the token cannot be guessed by timing.
bool SameToken(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

}  // namespace

int rpc::CodeOf(const Status& status) {
  switch (status.code()) {
    case StatusCode::kInvalidArgument:
      return kInvalidParams;
    case StatusCode::kNotFound:
      return kNotFound;
    case StatusCode::kFailedPrecondition:
    case StatusCode::kAborted:
      return kRefused;
    case StatusCode::kUnavailable:
    case StatusCode::kDeadlineExceeded:
      return kUnavailable;
    default:
      return kInternalError;
  }
}

void RpcDispatcher::Add(const std::string& method, bool mutating, Handler handler) {
  methods_[method] = Method{mutating, std::move(handler), {}};
}

void RpcDispatcher::AddText(const std::string& method, bool mutating, TextHandler handler) {
  methods_[method] = Method{mutating, {}, std::move(handler)};
}

std::vector<std::string> RpcDispatcher::methods() const {
  std::vector<std::string> out{"auth"};
  for (const auto& [name, m] : methods_) out.push_back(name);
  return out;
}

std::string RpcDispatcher::ErrorLine(int code, const std::string& message) {
  return Text(Error(nullptr, code, message));
}

std::string RpcDispatcher::Call(const json& request, CallContext& context) const {
  // The id, when it is one the specification allows (string, number or null).
  const bool has_id = request.is_object() && request.contains("id");
  json id = nullptr;
  if (has_id &&
      (request["id"].is_string() || request["id"].is_number() || request["id"].is_null())) {
    id = request["id"];
  }
  if (!request.is_object() || request.value("jsonrpc", json()) != "2.0" ||
      !request.contains("method") || !request["method"].is_string() ||
      (has_id &&
       !(request["id"].is_string() || request["id"].is_number() || request["id"].is_null()))) {
    return Text(Error(id, rpc::kInvalidRequest,
                      "invalid request: expected {\"jsonrpc\": \"2.0\", \"method\": NAME, "
                      "\"params\": {...}, \"id\": ...}"));
  }
  const std::string method = request["method"];
  json params = request.contains("params") ? request["params"] : json::object();
  const auto reply = [&](const json& response) { return has_id ? Text(response) : ""; };
  const auto result_text = [&](const std::string& result) {
    return has_id ? "{\"jsonrpc\":\"2.0\",\"result\":" + result + ",\"id\":" + Text(id) + "}" : "";
  };
  if (!params.is_object()) {
    return reply(Error(id, params.is_array() ? rpc::kInvalidParams : rpc::kInvalidRequest,
                       "params must be an object of named parameters"));
  }
  if (method == "auth") {
    if (!params.contains("token") || !params["token"].is_string()) {
      return reply(Error(id, rpc::kInvalidParams, "auth: expected {\"token\": TEXT}"));
    }
    if (token_.empty() || !SameToken(params["token"].get<std::string>(), token_)) {
      return reply(Error(id, rpc::kUnauthorized, "auth: wrong token"));
    }
    context.authorized = true;
    return result_text(R"({"authorized":true})");
  }
  const auto m = methods_.find(method);
  if (m == methods_.end()) {
    return reply(Error(id, rpc::kMethodNotFound,
                       "method '" + method + "' not found" + DidYouMean(method, methods())));
  }
  if (m->second.mutating && !context.authorized) {
    return reply(
        Error(id, rpc::kUnauthorized,
              "method '" + method + "' changes the exploration: call auth with the token first"));
  }
  Result<std::string> result = [&]() -> Result<std::string> {
    try {
      if (m->second.text_handler) return m->second.text_handler(params, context);
      Result<json> r = m->second.handler(params, context);
      if (!r.ok()) return r.status();
      return Text(*r);
    } catch (const std::exception& e) {
      return Internal(method + ": " + e.what());
    }
  }();
  if (!result.ok())
    return reply(Error(id, rpc::CodeOf(result.status()), result.status().message()));
  return result_text(*result);
}

std::string RpcDispatcher::HandleLine(const std::string& line, CallContext& context,
                                      const JsonLimits& limits) const {
  if (line.size() > limits.max_bytes) {
    return ErrorLine(rpc::kTooLarge, "message of " + std::to_string(line.size()) +
                                         " bytes; at most " + std::to_string(limits.max_bytes) +
                                         " are read");
  }
  Result<json> parsed = ParseJsonText("request", line, limits);
  if (!parsed.ok()) return ErrorLine(rpc::kParseError, "parse error: " + parsed.status().message());
  const json& message = *parsed;
  if (message.is_array()) {
    if (message.empty()) return ErrorLine(rpc::kInvalidRequest, "invalid request: an empty batch");
    std::string responses;
    for (const json& request : message) {
      const std::string r = Call(request, context);
      if (!r.empty()) responses += (responses.empty() ? "[" : ",") + r;
    }
    return responses.empty() ? "" : responses + "]";
  }
  return Call(message, context);
}

}  // namespace aex::daemon
