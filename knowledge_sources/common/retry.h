// Device calls: a call that timed out (kDeadlineExceeded: the reading never arrived) is made
// again, as a real controller would re-request a lost reply; any other answer is final. A
// sensor that keeps timing out still fails the call after `attempts` tries, and the
// scheduler's health tracking sees it. And the reason a failed call gives its action, in the
// words the scheduler reads.
#pragma once

#include <string>

#include "base/status.h"

namespace aex::knowledge_sources {

inline constexpr int kDeviceAttempts = 3;

template <typename Call>
auto RetryOnTimeout(Call&& call, int attempts = kDeviceAttempts) -> decltype(call()) {
  auto result = call();
  for (int i = 1; i < attempts && !result.ok() && result.status().code() == StatusCode::kDeadlineExceeded; ++i) {
    result = call();
  }
  return result;
}

// "unreachable: ..." for a pose the arm cannot take (the scheduler drops the activation at
// once), the message itself for a NotFound (a measurement's own "no return: ...", "no contact:
// ..."), "aborted: ..." for a stopped arm, "sensor failed: ..." otherwise, a timeout as "sensor
// failed: timed out: ..." (both count against the sensor's health).
inline std::string FailureReason(const Status& status) {
  switch (status.code()) {
    case StatusCode::kFailedPrecondition: return "unreachable: " + status.message();
    case StatusCode::kDeadlineExceeded: return "sensor failed: timed out: " + status.message();
    case StatusCode::kAborted: return "aborted: " + status.message();
    case StatusCode::kNotFound: return status.message();
    default: return "sensor failed: " + status.message();
  }
}

}  // namespace aex::knowledge_sources
