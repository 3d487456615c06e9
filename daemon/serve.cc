#include "daemon/serve.h"

#include <systemd/sd-daemon.h>

#include <boost/asio.hpp>
#include <chrono>
#include <iostream>
#include <thread>

#include "daemon/server.h"
#include "daemon/service.h"

namespace aex::daemon {

int Serve(const ServiceConfig& config) {
  Result<std::unique_ptr<Service>> service = Service::Start(config);
  if (!service.ok()) {
    std::cerr << "level=error msg=\"" << service.status().message() << "\"\n";
    return 1;
  }
  boost::asio::io_context io;
  boost::asio::steady_timer watchdog(io);
  Result<std::unique_ptr<RpcServer>> server = RpcServer::Listen(
      io, config.listen_host, config.listen_port, config.limits, (*service)->dispatcher(),
      [s = service->get()](CallContext& cursor, size_t max) { return s->EventLines(cursor, max); });
  if (!server.ok()) {
    (*service)->Log("error", server.status().message());
    return 1;
  }
  boost::asio::signal_set signals(io, SIGTERM, SIGINT, SIGHUP);
  std::function<void(const boost::system::error_code&, int)> on_signal;
  on_signal = [&](const boost::system::error_code& ec, int signal) {
    if (ec) return;
    if (signal == SIGHUP) {
      (*service)->ReloadRules();
      signals.async_wait(on_signal);
      return;
    }
    (*service)->Log("info",
                    std::string("stopping on ") + (signal == SIGTERM ? "SIGTERM" : "SIGINT"));
    (*service)->Shutdown("stopped by a signal");
    (*server)->Stop();
    watchdog.cancel();
    io.stop();
  };
  signals.async_wait(on_signal);
  // systemd (Type=notify): ready once listening; the watchdog fed while the exploration
  // thread answers; STATUS says how the exploration is doing. Without systemd these do nothing.
  uint64_t watchdog_us = 0;
  const bool watched = sd_watchdog_enabled(0, &watchdog_us) > 0;
  std::function<void(const boost::system::error_code&)> feed;
  feed = [&](const boost::system::error_code& ec) {
    if (ec) return;
    const std::string status = (*service)->StatusLine();
    if (!status.empty())
      sd_notify(0, ("STATUS=" + status + (watched ? "\nWATCHDOG=1" : "")).c_str());
    watchdog.expires_after(std::chrono::microseconds(watched ? watchdog_us / 3 : 5000000));
    watchdog.async_wait(feed);
  };
  (*service)->set_on_change([s = server->get()] { s->Wake(); });
  const std::string where = config.listen_host + ":" + std::to_string((*server)->port());
  (*service)->Log("info", "listening on " + where);
  sd_notify(0, ("READY=1\nSTATUS=listening on " + where).c_str());
  feed({});
  io.run();
  sd_notify(0, "STOPPING=1\nSTATUS=stopping: committing what was done");
  // The service first: it joins the exploration thread (after it committed and recorded the
  // stop), the last to wake the server.
  service->reset();
  server->reset();
  return 0;
}

}  // namespace aex::daemon
