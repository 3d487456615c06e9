// Peer: a raw TCP client of a JSON-lines server on loopback, for tests: send text, read a
// line, call a method, see whether the server closed the connection.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <string>

namespace aex::testing {

// A raw TCP peer.
class Peer {
 public:
  // `receive_buffer`: the socket's receive buffer in bytes (0: the system's), set before
  // connecting, so that a test can be a client that reads slowly.
  explicit Peer(int port, int receive_buffer = 0) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (receive_buffer > 0)
      ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof receive_buffer);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    timeval tv{10, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~Peer() { ::close(fd_); }
  bool connected() const { return connected_; }
  void Send(const std::string& text) { (void)!::write(fd_, text.data(), text.size()); }
  // True when a line is buffered or the socket has something to read within `timeout_ms`.
  bool Readable(int timeout_ms) {
    if (buffer_.find('\n') != std::string::npos) return true;
    pollfd p{fd_, POLLIN, 0};
    return ::poll(&p, 1, timeout_ms) > 0;
  }
  // The next line, or "" when the daemon closed the connection.
  std::string Line() {
    while (true) {
      const size_t nl = buffer_.find('\n');
      if (nl != std::string::npos) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return line;
      }
      char chunk[4096];
      const ssize_t n = ::read(fd_, chunk, sizeof chunk);
      if (n <= 0) return "";
      buffer_.append(chunk, static_cast<size_t>(n));
    }
  }
  nlohmann::json Call(const nlohmann::json& request) {
    Send(request.dump() + "\n");
    const std::string line = Line();
    return line.empty() ? nlohmann::json() : nlohmann::json::parse(line);
  }
  // True when the daemon closed the connection (read gives end of file).
  bool Closed() {
    char c;
    return ::read(fd_, &c, 1) == 0;
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
  std::string buffer_;
};

}  // namespace aex::testing
