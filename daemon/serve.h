// `aexd serve`: the service on the network until SIGTERM or SIGINT (the running action is
// aborted, what was done committed, the database closed); SIGHUP reloads the rules. Logs go to
// standard error, one key=value line each, for journald. With libsystemd it tells systemd when
// it is ready and how it is doing (Type=notify).
#pragma once

#include "daemon/config.h"

namespace aex::daemon {

// Returns the process's exit code.
int Serve(const ServiceConfig& config);

}  // namespace aex::daemon
