// A device call that timed out (kDeadlineExceeded: the reading never arrived) is made again,
// as a real controller would re-request a lost reply; any other answer is final. A sensor
// that keeps timing out still fails the call after `attempts` tries, and the scheduler's
// health tracking sees it.
#pragma once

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

}  // namespace aex::knowledge_sources
