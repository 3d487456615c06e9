// RpcServer: the JSON-RPC dispatcher on TCP, one JSON object a line (newline-delimited), with
// Boost.Asio. Each connection reads a line, answers it, and reads the next; a line longer than
// the message limit is answered with -32005 and the connection closed; a client that says
// nothing for the idle timeout, or leaves a line unfinished past the read timeout, is closed;
// past the connection limit a new client is told so and closed. Other clients are served on
// meanwhile. A client that subscribed (CallContext::subscribed_after) is sent every event after
// its cursor as a notification {"method": "event", "params": {...}}, in order (at once after
// Wake(), else within 50 ms); one whose queue
// passes the limit is sent {"method": "dropped"} and closed, so a slow client never slows the
// exploration.
//
// Runs on the io_context it is given, which one thread runs (a connection's handlers are not
// synchronised with each other otherwise); Stop() is safe from any thread.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "base/status.h"
#include "daemon/config.h"
#include "daemon/rpc.h"

namespace boost::asio {
class io_context;
}

namespace aex::daemon {

class RpcServer {
 public:
  // The notification lines of the events after the subscriber's cursor (its session and
  // CallContext::subscribed_after), at most `max`; the cursor advanced past them.
  using EventSource = std::function<std::vector<std::string>(CallContext& cursor, size_t max)>;

  // Listens on host:port (port 0: any free one). Errors: the address cannot be bound.
  static Result<std::unique_ptr<RpcServer>> Listen(boost::asio::io_context& io,
                                                   const std::string& host, int port,
                                                   const ServiceLimits& limits,
                                                   const RpcDispatcher& dispatcher,
                                                   EventSource events = {});
  // Destroy it after the io_context has stopped running.
  ~RpcServer();

  int port() const;
  // Subscribers are sent the events that are new, now rather than at their next check (every
  // 50 ms). Safe from any thread; wakes that come while one is pending are one.
  void Wake();
  // Stops accepting and closes every connection.
  void Stop();

  struct Impl;  // the listening socket and the open connections

 private:
  explicit RpcServer(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<Impl> impl_;
};

}  // namespace aex::daemon
