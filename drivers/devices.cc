#include "drivers/devices.h"

namespace aex::drivers {

const char* Name(HealthState state) {
  switch (state) {
    case HealthState::kOk:
      return "ok";
    case HealthState::kDegraded:
      return "degraded";
    case HealthState::kFailed:
      return "failed";
    case HealthState::kUnavailable:
      return "unavailable";
  }
  return "?";
}

}  // namespace aex::drivers
