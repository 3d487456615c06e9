// The injected faults of one simulated device (docs/scene-format.md "faults"), and its health.
#pragma once

#include <cmath>
#include <random>
#include <string>

#include "base/status.h"
#include "drivers/devices.h"
#include "drivers/sim/scene.h"

namespace aex::drivers::sim {

class DeviceFaults {
 public:
  DeviceFaults(const Scene& scene, const std::string& sensor) : sensor_(sensor) {
    for (const Fault& f : scene.faults) {
      if (f.sensor != sensor) continue;
      if (f.mode == "unavailable") unavailable_ = true;
      if (f.mode == "fails_after") fails_after_ = f.actions;
      if (f.mode == "dropout") dropout_ = f.probability;
      if (f.mode == "timeout") timeout_ = f.probability;
      if (f.mode == "dead_taxels") dead_fraction_ = f.fraction;
    }
  }

  // Called at the start of every call to the device: counts the use and fails it when the
  // device is unavailable, has failed, or times out this time.
  Status Use(std::mt19937_64& rng) {
    if (unavailable_)
      return Unavailable(sensor_ + " is unavailable (it reported itself unusable at start)");
    if (fails_after_ >= 0 && uses_ >= fails_after_) {
      failed_ = true;
      return Unavailable(sensor_ + " has failed after " + std::to_string(uses_) + " uses");
    }
    ++uses_;
    if (timeout_ > 0 && std::uniform_real_distribution<double>(0, 1)(rng) < timeout_) {
      ++timeouts_;
      return DeadlineExceeded(sensor_ + " did not answer in time");
    }
    return Status::Ok();
  }
  // Whether this reading drops out (fault-injected dropouts only).
  bool Dropout(std::mt19937_64& rng) const {
    return dropout_ > 0 && std::uniform_real_distribution<double>(0, 1)(rng) < dropout_;
  }
  double dead_fraction() const { return dead_fraction_; }

  Health health() const {
    Health h;
    h.uses = uses_;
    if (unavailable_) {
      h.state = HealthState::kUnavailable;
      h.reason = "unavailable from the start";
    } else if (failed_ || (fails_after_ >= 0 && uses_ >= fails_after_)) {
      h.state = HealthState::kFailed;
      h.reason = "failed after " + std::to_string(uses_) + " uses";
    } else if (timeouts_ > 0 || dropout_ > 0 || dead_fraction_ > 0) {
      h.state = HealthState::kDegraded;
      h.reason = timeouts_ > 0 ? std::to_string(timeouts_) + " timeouts"
                 : dropout_ > 0
                     ? "readings drop out"
                     : std::to_string(static_cast<int>(std::lround(dead_fraction_ * 100))) +
                           " % of the taxels are dead";
    }
    return h;
  }

 private:
  std::string sensor_;
  bool unavailable_ = false;
  bool failed_ = false;
  int fails_after_ = -1;
  double dropout_ = 0, timeout_ = 0, dead_fraction_ = 0;
  int64_t uses_ = 0, timeouts_ = 0;
};

}  // namespace aex::drivers::sim
