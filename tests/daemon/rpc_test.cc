// The JSON-RPC 2.0 specification's own examples (section 7) against the dispatcher, with
// methods like the specification's: "subtract" (named params) and "update"/"notify_hello"
// (notifications), "get_data". Our protocol takes named params only: the positional examples
// get -32602.
#include "daemon/rpc.h"

#include <gtest/gtest.h>

namespace aex::daemon {
namespace {

using nlohmann::json;

class RpcTest : public ::testing::Test {
 protected:
  RpcTest() {
    d_.Add("subtract", false, [](const json& p, CallContext&) -> Result<json> {
      if (!p.contains("minuend") || !p.contains("subtrahend"))
        return InvalidArgument("expected minuend, subtrahend");
      return json(p["minuend"].get<int>() - p["subtrahend"].get<int>());
    });
    d_.Add("sum", false, [](const json& p, CallContext&) -> Result<json> {
      int s = 0;
      for (const json& x : p["values"]) s += x.get<int>();
      return json(s);
    });
    d_.Add("update", false, [this](const json&, CallContext&) -> Result<json> {
      ++updates_;
      return json(nullptr);
    });
    d_.Add("notify_hello", false, [this](const json&, CallContext&) -> Result<json> {
      ++updates_;
      return json(nullptr);
    });
    d_.Add("get_data", false, [](const json&, CallContext&) -> Result<json> {
      return json::array({"hello", 5});
    });
    d_.Add("change", true,
           [](const json&, CallContext&) -> Result<json> { return json("changed"); });
    d_.SetToken("0123456789abcdef0123");
  }
  json Call(const std::string& line) {
    const std::string reply = d_.HandleLine(line, context_, limits_);
    return reply.empty() ? json() : json::parse(reply);
  }
  static json Err(int code, const json& id) { return {{"code", code}, {"id", id}}; }
  // The error part of a response, without the message.
  static json ErrOf(const json& r) { return {{"code", r["error"]["code"]}, {"id", r["id"]}}; }

  RpcDispatcher d_;
  CallContext context_;
  JsonLimits limits_;
  int updates_ = 0;
};

TEST_F(RpcTest, ACallWithNamedParamsEchoesItsId) {
  EXPECT_EQ(
      Call(
          R"({"jsonrpc": "2.0", "method": "subtract", "params": {"subtrahend": 23, "minuend": 42}, "id": 3})"),
      json::parse(R"({"jsonrpc": "2.0", "result": 19, "id": 3})"));
  EXPECT_EQ(
      Call(
          R"({"jsonrpc": "2.0", "method": "subtract", "params": {"minuend": 42, "subtrahend": 23}, "id": "x"})"),
      json::parse(R"({"jsonrpc": "2.0", "result": 19, "id": "x"})"));
}

TEST_F(RpcTest, PositionalParamsAreInvalidParams) {
  EXPECT_EQ(ErrOf(Call(R"({"jsonrpc": "2.0", "method": "subtract", "params": [42, 23], "id": 1})")),
            Err(rpc::kInvalidParams, 1));
}

TEST_F(RpcTest, ANotificationGetsNoResponse) {
  EXPECT_TRUE(
      Call(R"({"jsonrpc": "2.0", "method": "update", "params": {"values": [1, 2, 3, 4, 5]}})")
          .is_null());
  EXPECT_TRUE(Call(R"({"jsonrpc": "2.0", "method": "foobar"})").is_null());  // not even an error
  EXPECT_EQ(updates_, 1);
}

TEST_F(RpcTest, TheStandardErrors) {
  EXPECT_EQ(ErrOf(Call(R"({"jsonrpc": "2.0", "method": "foobar", "id": "1"})")),
            Err(rpc::kMethodNotFound, "1"));
  EXPECT_EQ(ErrOf(Call(R"({"jsonrpc": "2.0", "method": "foobar, "params": "bar", "baz])")),
            Err(rpc::kParseError, nullptr));
  EXPECT_EQ(ErrOf(Call(R"({"jsonrpc": "2.0", "method": 1, "params": "bar"})")),
            Err(rpc::kInvalidRequest, nullptr));
  EXPECT_EQ(ErrOf(Call(R"({"method": "subtract", "id": 4})")), Err(rpc::kInvalidRequest, 4));
  EXPECT_EQ(
      ErrOf(Call(R"({"jsonrpc": "2.0", "method": "subtract", "params": {"minuend": 1}, "id": 5})")),
      Err(rpc::kInvalidParams, 5));
  EXPECT_EQ(ErrOf(Call(R"("a string")")), Err(rpc::kInvalidRequest, nullptr));
  // Nesting past the limit is a parse error before anything is built from it.
  EXPECT_EQ(ErrOf(Call(std::string(200000, '[') + std::string(200000, ']'))),
            Err(rpc::kParseError, nullptr));
  limits_.max_bytes = 100;
  EXPECT_EQ(ErrOf(Call(R"({"jsonrpc": "2.0", "method": "get_data", "id": 1, "pad": ")" +
                       std::string(200, 'x') + "\"}")),
            Err(rpc::kTooLarge, nullptr));
}

TEST_F(RpcTest, Batches) {
  EXPECT_EQ(
      ErrOf(Call(R"([{"jsonrpc": "2.0", "method": "sum", "params": {"values": [1,2,4]}, "id": "1"},
                           {"jsonrpc": "2.0", "method")")),
      Err(rpc::kParseError, nullptr));
  EXPECT_EQ(ErrOf(Call("[]")), Err(rpc::kInvalidRequest, nullptr));
  json one = Call("[1]");
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(ErrOf(one[0]), Err(rpc::kInvalidRequest, nullptr));
  json three = Call("[1,2,3]");
  ASSERT_EQ(three.size(), 3u);
  for (const json& r : three) EXPECT_EQ(ErrOf(r), Err(rpc::kInvalidRequest, nullptr));
  json mixed = Call(R"([
        {"jsonrpc": "2.0", "method": "sum", "params": {"values": [1,2,4]}, "id": "1"},
        {"jsonrpc": "2.0", "method": "notify_hello", "params": {"values": [7]}},
        {"jsonrpc": "2.0", "method": "subtract", "params": {"minuend": 42, "subtrahend": 23}, "id": "2"},
        {"foo": "boo"},
        {"jsonrpc": "2.0", "method": "foo.get", "params": {"name": "myself"}, "id": "5"},
        {"jsonrpc": "2.0", "method": "get_data", "id": "9"}])");
  ASSERT_EQ(mixed.size(), 5u);  // the notification has none
  EXPECT_EQ(mixed[0], json::parse(R"({"jsonrpc": "2.0", "result": 7, "id": "1"})"));
  EXPECT_EQ(mixed[1], json::parse(R"({"jsonrpc": "2.0", "result": 19, "id": "2"})"));
  EXPECT_EQ(ErrOf(mixed[2]), Err(rpc::kInvalidRequest, nullptr));
  EXPECT_EQ(ErrOf(mixed[3]), Err(rpc::kMethodNotFound, "5"));
  EXPECT_EQ(mixed[4], json::parse(R"({"jsonrpc": "2.0", "result": ["hello", 5], "id": "9"})"));
  EXPECT_TRUE(Call(R"([{"jsonrpc": "2.0", "method": "notify_sum", "params": {"values": [1,2,4]}},
                       {"jsonrpc": "2.0", "method": "notify_hello", "params": {"values": [7]}}])")
                  .is_null());
}

TEST_F(RpcTest, AMethodThatChangesSomethingNeedsTheToken) {
  const std::string change = R"({"jsonrpc": "2.0", "method": "change", "id": 1})";
  EXPECT_EQ(ErrOf(Call(change)), Err(rpc::kUnauthorized, 1));
  EXPECT_EQ(
      ErrOf(Call(R"({"jsonrpc": "2.0", "method": "auth", "params": {"token": "guess"}, "id": 2})")),
      Err(rpc::kUnauthorized, 2));
  EXPECT_EQ(ErrOf(Call(change)), Err(rpc::kUnauthorized, 1));
  EXPECT_EQ(
      Call(
          R"({"jsonrpc": "2.0", "method": "auth", "params": {"token": "0123456789abcdef0123"}, "id": 3})")
          ["result"]["authorized"],
      true);
  EXPECT_EQ(Call(change)["result"], "changed");
  // A method's message names the closest one.
  EXPECT_EQ(Call(R"({"jsonrpc": "2.0", "method": "chnge", "id": 4})")["error"]["message"],
            "method 'chnge' not found (did you mean 'change'?)");
}

}  // namespace
}  // namespace aex::daemon
