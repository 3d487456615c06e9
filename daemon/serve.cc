#include "daemon/serve.h"

#include <boost/asio.hpp>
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
  Result<std::unique_ptr<RpcServer>> server = RpcServer::Listen(
      io, config.listen_host, config.listen_port, config.limits, (*service)->dispatcher(),
      [s = service->get()](int64_t after, size_t max, int64_t* last) {
        return s->EventLines(after, max, last);
      });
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
    io.stop();
  };
  signals.async_wait(on_signal);
  (*service)->Log("info",
                  "listening on " + config.listen_host + ":" + std::to_string((*server)->port()));
  io.run();
  server->reset();
  service->reset();  // joins the exploration thread after it committed and recorded the stop
  return 0;
}

}  // namespace aex::daemon
