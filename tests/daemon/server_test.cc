// RpcServer in this process, on a free loopback port, with an event source of our own: a
// subscriber that keeps up receives every event in order; one that stops reading is told it is
// dropped and closed once its queue passes the limit, while the server goes on answering the
// others at once.
#include "daemon/server.h"

#include <gtest/gtest.h>

#include <boost/asio.hpp>
#include <thread>

#include "support/peer.h"

namespace aex::daemon {
namespace {

using aex::testing::Peer;
using nlohmann::json;

// Events 1..total, each carrying `padding` bytes, produced as fast as they are asked for.
class Server {
 public:
  Server(int64_t total, size_t padding, int max_queued) {
    dispatcher_.Add("ping", false,
                    [](const json&, CallContext&) -> Result<json> { return json("pong"); });
    dispatcher_.Add("subscribe", false, [](const json& p, CallContext& c) -> Result<json> {
      c.subscribed_session = 1;
      c.subscribed_after = p.value("seq", int64_t{0});
      return json{{"subscribed", true}};
    });
    ServiceLimits limits;
    limits.max_queued_messages = max_queued;
    const std::string pad(padding, 'x');
    server_ = std::move(*RpcServer::Listen(
        io_, "127.0.0.1", 0, limits, dispatcher_, [total, pad](CallContext& c, size_t max) {
          std::vector<std::string> lines;
          while (lines.size() < max && c.subscribed_after < total) {
            ++c.subscribed_after;
            lines.push_back(json{{"jsonrpc", "2.0"},
                                 {"method", "event"},
                                 {"params", {{"seq", c.subscribed_after}, {"pad", pad}}}}
                                .dump());
          }
          return lines;
        }));
    thread_ = std::thread([this] { io_.run(); });
  }
  ~Server() {
    server_->Stop();
    io_.stop();
    thread_.join();
  }
  int port() const { return server_->port(); }

 private:
  boost::asio::io_context io_;
  RpcDispatcher dispatcher_;
  std::unique_ptr<RpcServer> server_;
  std::thread thread_;
};

json Subscribe(Peer& p) {
  return p.Call({{"jsonrpc", "2.0"}, {"method", "subscribe"}, {"params", {{"seq", 0}}}, {"id", 1}});
}

TEST(ServerTest, ASubscriberThatKeepsUpGetsEveryEventInOrder) {
  Server server(/*total=*/20000, /*padding=*/100, /*max_queued=*/1024);
  Peer p(server.port());
  ASSERT_EQ(Subscribe(p)["result"]["subscribed"], true);
  for (int64_t seq = 1; seq <= 20000; ++seq) {
    const std::string line = p.Line();
    ASSERT_FALSE(line.empty()) << "closed before event " << seq;
    ASSERT_EQ(json::parse(line)["params"]["seq"], seq);
  }
}

TEST(ServerTest, ASlowSubscriberIsToldAndDroppedWhileTheOthersAreServed) {
  // 200,000 events of 2 kB: far more than the sockets' buffers hold.
  Server server(/*total=*/200000, /*padding=*/2000, /*max_queued=*/64);
  Peer slow(server.port(), /*receive_buffer=*/4096);
  ASSERT_EQ(Subscribe(slow)["result"]["subscribed"], true);
  // While the slow one reads nothing, another client is answered.
  Peer other(server.port());
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(other.Call({{"jsonrpc", "2.0"}, {"method", "ping"}, {"id", i}})["result"], "pong");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // What it finally reads: events in order from the first, then why it was dropped, then the end.
  int64_t last = 0;
  json dropped;
  while (true) {
    const std::string line = slow.Line();
    if (line.empty()) break;
    const json m = json::parse(line);
    if (m["method"] == "dropped") {
      dropped = m;
      continue;
    }
    ASSERT_TRUE(dropped.is_null()) << "an event after the drop notice";
    ASSERT_EQ(m["params"]["seq"], last + 1);
    last = m["params"]["seq"];
  }
  ASSERT_FALSE(dropped.is_null()) << "never dropped; read up to event " << last;
  EXPECT_LT(last, 200000);
  EXPECT_NE(dropped["params"]["reason"].get<std::string>().find("more than 64 messages queued"),
            std::string::npos)
      << dropped.dump();
  // It says where to resume from: at or after the last event it received.
  EXPECT_GE(dropped["params"]["last_seq_sent"].get<int64_t>(), last);
  EXPECT_EQ(other.Call({{"jsonrpc", "2.0"}, {"method", "ping"}, {"id", 99}})["result"], "pong");
}

}  // namespace
}  // namespace aex::daemon
