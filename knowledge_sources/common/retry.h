// Device calls: a call that timed out (kDeadlineExceeded: the reading never arrived) is made
// again, as a real controller would re-request a lost reply; any other answer is final. A
// sensor that keeps timing out still fails the call after `attempts` tries, and the
// scheduler's health tracking sees it. And the failure a failed call gives its action.
#pragma once

#include <string>

#include "base/status.h"
#include "blackboard/action_batch.h"

namespace aex::knowledge_sources {

inline constexpr int kDeviceAttempts = 3;

template <typename Call>
auto RetryOnTimeout(Call&& call, int attempts = kDeviceAttempts) -> decltype(call()) {
  auto result = call();
  for (int i = 1;
       i < attempts && !result.ok() && result.status().code() == StatusCode::kDeadlineExceeded;
       ++i) {
    result = call();
  }
  return result;
}

// The failure a device call's error gives its action: kUnreachable ("unreachable: ...") for a
// pose the arm cannot take (the scheduler drops the activation at once), kNoReading with the
// message itself for a NotFound (a measurement's own "no return: ...", "no contact: ..."),
// kAborted ("aborted: ...") for a stopped arm, kSensorFault ("sensor failed: ...") otherwise,
// a timeout as "sensor failed: timed out: ..." (both count against the sensor's health).
inline blackboard::Failure FailureOf(const Status& status) {
  using blackboard::FailureKind;
  switch (status.code()) {
    case StatusCode::kFailedPrecondition:
      return {FailureKind::kUnreachable, "unreachable: " + status.message()};
    case StatusCode::kDeadlineExceeded:
      return {FailureKind::kSensorFault, "sensor failed: timed out: " + status.message()};
    case StatusCode::kAborted:
      return {FailureKind::kAborted, "aborted: " + status.message()};
    case StatusCode::kNotFound:
      return {FailureKind::kNoReading, status.message()};
    default:
      return {FailureKind::kSensorFault, "sensor failed: " + status.message()};
  }
}

}  // namespace aex::knowledge_sources
