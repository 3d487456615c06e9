#include "daemon/server.h"

#include <atomic>
#include <boost/asio.hpp>
#include <chrono>
#include <deque>
#include <nlohmann/json.hpp>
#include <set>

namespace aex::daemon {

namespace asio = boost::asio;
using asio::ip::tcp;
using Clock = std::chrono::steady_clock;

class Connection;

struct RpcServer::Impl : std::enable_shared_from_this<RpcServer::Impl> {
  Impl(asio::io_context& io, const ServiceLimits& l, const RpcDispatcher& d)
      : acceptor(io), limits(l), dispatcher(d) {}
  void Accept();
  tcp::acceptor acceptor;
  ServiceLimits limits;
  const RpcDispatcher& dispatcher;
  std::mutex mu;
  std::set<std::shared_ptr<Connection>> open;  // guarded by mu
  std::atomic<bool> stopped{false};
  std::atomic<bool> wake_pending{false};
  int port = 0;
  RpcServer::EventSource events;
};

// One client: reads lines and answers each; a subscriber is also sent every event after its
// cursor. Everything it sends goes through one queue, written in order.
class Connection : public std::enable_shared_from_this<Connection> {
 public:
  Connection(tcp::socket socket, std::shared_ptr<RpcServer::Impl> server)
      : socket_(std::move(socket)), timer_(socket_.get_executor()), server_(std::move(server)) {
    boost::system::error_code ec;
    const auto remote = socket_.remote_endpoint(ec);
    context_.peer = ec ? "?" : remote.address().to_string() + ":" + std::to_string(remote.port());
  }

  void Start() {
    last_activity_ = Clock::now();
    Watch();
    Read();
  }

  void Close() {
    boost::system::error_code ignored;
    socket_.shutdown(tcp::socket::shutdown_both, ignored);
    socket_.close(ignored);
    timer_.cancel();
  }

  // A subscriber not writing is sent what is new now (I/O thread).
  void Poke() {
    if (socket_.is_open() && !closing_ && !writing_ && context_.subscribed_after >= 0) Push();
  }

  // Sends `line` (after what is queued) and then closes.
  void Refuse(const std::string& line) {
    closing_ = true;
    Send(line);
  }

 private:
  void Forget() {
    std::lock_guard<std::mutex> lock(server_->mu);
    server_->open.erase(shared_from_this());
  }

  void Send(std::string line) {
    out_.push_back(std::move(line) + "\n");
    if (!writing_) Write();
  }

  // Writes what is queued, as many lines as fit in 64 kB with one write.
  void Write() {
    if (out_.empty()) {
      writing_ = false;
      if (closing_) {
        Close();
        Forget();
        return;
      }
      // A subscriber that has taken everything sent is sent what came since at once, not at
      // the next tick.
      if (context_.subscribed_after >= 0) Push();
      return;
    }
    writing_ = true;
    sending_.clear();
    while (!out_.empty() && (sending_.empty() || sending_.size() + out_.front().size() <= 65536)) {
      sending_ += out_.front();
      out_.pop_front();
    }
    asio::async_write(socket_, asio::buffer(sending_),
                      [self = shared_from_this()](boost::system::error_code ec, size_t) {
                        if (ec) {
                          self->Close();
                          self->Forget();
                          return;
                        }
                        self->Write();
                      });
  }

  // Every 50 ms: a subscriber is sent the events after its cursor; a client idle too long, or
  // slow to finish a line, is closed.
  void Watch() {
    timer_.expires_after(std::chrono::milliseconds(50));
    timer_.async_wait([self = shared_from_this()](boost::system::error_code ec) {
      if (ec || !self->socket_.is_open() || self->closing_) return;
      const auto now = Clock::now();
      const double idle = std::chrono::duration<double>(now - self->last_activity_).count();
      const double partial = std::chrono::duration<double>(now - self->line_started_).count();
      if (self->context_.subscribed_after >= 0) {
        self->Push();
      } else if (idle > self->server_->limits.idle_timeout_s) {
        self->Refuse(RpcDispatcher::ErrorLine(rpc::kUnavailable, "idle for too long; closing"));
        return;
      }
      if (!self->buffer_.empty() && partial > self->server_->limits.read_timeout_s) {
        self->Refuse(RpcDispatcher::ErrorLine(rpc::kInvalidRequest,
                                              "a line was begun and not ended; closing"));
        return;
      }
      if (!self->closing_) self->Watch();
    });
  }

  // The events after the cursor, as notifications; a subscriber that does not read them fast
  // enough is told and dropped, so that it never holds anything up.
  void Push() {
    if (!server_->events) return;
    const size_t limit = static_cast<size_t>(server_->limits.max_queued_messages);
    const CallContext before = context_;
    std::vector<std::string> lines = server_->events(context_, 256);
    if (lines.empty()) return;
    if (out_.size() + lines.size() > limit) {
      const nlohmann::json dropped = {{"jsonrpc", "2.0"},
                                      {"method", "dropped"},
                                      {"params",
                                       {{"reason", "the client did not keep up: more than " +
                                                       std::to_string(limit) + " messages queued"},
                                        {"session", before.subscribed_session},
                                        {"last_seq_sent", before.subscribed_after}}}};
      out_.clear();  // what is being written (sending_) stays until its write completes
      Refuse(dropped.dump());
      return;
    }
    for (std::string& l : lines) Send(std::move(l));
  }

  void Read() {
    auto self = shared_from_this();
    socket_.async_read_some(asio::buffer(chunk_), [self](boost::system::error_code ec, size_t n) {
      if (ec) {
        self->Close();
        self->Forget();
        return;
      }
      self->last_activity_ = Clock::now();
      if (self->buffer_.empty()) self->line_started_ = self->last_activity_;
      self->buffer_.append(self->chunk_.data(), n);
      self->Drain();
    });
  }

  // Answers every whole line in the buffer, then reads on.
  void Drain() {
    const size_t max = static_cast<size_t>(server_->limits.max_message_bytes);
    while (!closing_) {
      const size_t nl = buffer_.find('\n');
      if (nl == std::string::npos) {
        if (buffer_.size() > max) {
          Refuse(RpcDispatcher::ErrorLine(
              rpc::kTooLarge, "message longer than " + std::to_string(max) + " bytes; closing"));
          return;
        }
        Read();
        return;
      }
      std::string line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      line_started_ = Clock::now();
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.find_first_not_of(" \t") == std::string::npos) continue;
      if (line.size() > max) {
        Refuse(RpcDispatcher::ErrorLine(
            rpc::kTooLarge, "message longer than " + std::to_string(max) + " bytes; closing"));
        return;
      }
      JsonLimits limits;
      limits.max_bytes = max;
      limits.max_depth = server_->limits.max_depth;
      // A method that needs the exploration thread waits for it here (at most the step it is
      // in: the robot's time is simulated, so a step takes milliseconds).
      const std::string reply = server_->dispatcher.HandleLine(line, context_, limits);
      if (!reply.empty()) Send(reply);
    }
  }

  tcp::socket socket_;
  asio::steady_timer timer_;
  std::shared_ptr<RpcServer::Impl> server_;
  CallContext context_;
  std::array<char, 8192> chunk_;
  std::string buffer_;
  std::deque<std::string> out_;  // queued lines, each with its newline
  std::string sending_;          // the lines being written
  bool writing_ = false, closing_ = false;
  Clock::time_point last_activity_, line_started_;
};

void RpcServer::Impl::Accept() {
  acceptor.async_accept(
      [self = shared_from_this()](boost::system::error_code ec, tcp::socket socket) {
        if (self->stopped) return;
        if (!ec) {
          auto c = std::make_shared<Connection>(std::move(socket), self);
          bool full;
          {
            std::lock_guard<std::mutex> lock(self->mu);
            full = static_cast<int>(self->open.size()) >= self->limits.max_connections;
            self->open.insert(c);
          }
          if (full) {
            c->Refuse(RpcDispatcher::ErrorLine(rpc::kUnavailable,
                                               "too many connections (at most " +
                                                   std::to_string(self->limits.max_connections) +
                                                   "); try again later"));
          } else {
            c->Start();
          }
        }
        self->Accept();
      });
}

Result<std::unique_ptr<RpcServer>> RpcServer::Listen(asio::io_context& io, const std::string& host,
                                                     int port, const ServiceLimits& limits,
                                                     const RpcDispatcher& dispatcher,
                                                     EventSource events) {
  auto impl = std::make_shared<Impl>(io, limits, dispatcher);
  impl->events = std::move(events);
  boost::system::error_code ec;
  const asio::ip::address address = asio::ip::make_address(host, ec);
  if (ec) return InvalidArgument("listen address '" + host + "': " + ec.message());
  const tcp::endpoint endpoint(address, static_cast<uint16_t>(port));
  impl->acceptor.open(endpoint.protocol(), ec);
  if (!ec) impl->acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) impl->acceptor.bind(endpoint, ec);
  if (!ec) impl->acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    return Unavailable("cannot listen on " + host + ":" + std::to_string(port) + ": " +
                       ec.message());
  }
  impl->port = impl->acceptor.local_endpoint().port();
  impl->Accept();
  return std::unique_ptr<RpcServer>(new RpcServer(std::move(impl)));
}

namespace {

void CloseAll(RpcServer::Impl& impl) {
  boost::system::error_code ignored;
  impl.acceptor.close(ignored);
  std::set<std::shared_ptr<Connection>> open;
  {
    std::lock_guard<std::mutex> lock(impl.mu);
    open.swap(impl.open);
  }
  for (const auto& c : open) c->Close();
}

}  // namespace

RpcServer::~RpcServer() {
  impl_->stopped = true;
  CloseAll(*impl_);  // the io_context no longer runs (see the header)
}

int RpcServer::port() const { return impl_->port; }

void RpcServer::Wake() {
  if (impl_->stopped || impl_->wake_pending.exchange(true)) return;
  asio::post(impl_->acceptor.get_executor(), [impl = impl_] {
    impl->wake_pending = false;
    std::vector<std::shared_ptr<Connection>> open;
    {
      std::lock_guard<std::mutex> lock(impl->mu);
      open.assign(impl->open.begin(), impl->open.end());
    }
    for (const auto& c : open) c->Poke();
  });
}

void RpcServer::Stop() {
  if (impl_->stopped.exchange(true)) return;
  asio::post(impl_->acceptor.get_executor(), [impl = impl_] { CloseAll(*impl); });
}

}  // namespace aex::daemon
