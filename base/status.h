// Status and Result<T>: errors as values across module boundaries.
//
// Policy: a broken invariant inside a module is a bug and is asserted; anything that comes
// from outside (a file, a database, a sensor, the network, a caller's arguments) and is wrong
// yields a Status whose message says what happened and what was expected, so that a person
// can act on it. Exceptions never cross a module, plugin or protocol boundary.
//
// Both types are plain values and are thread-compatible (not synchronized).
#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace aex {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // the caller's input is malformed
  kNotFound,         // a named thing does not exist
  kAlreadyExists,
  kFailedPrecondition,  // the system is not in a state where this is allowed
  kCorrupt,             // stored data is damaged or foreign
  kUnavailable,         // a resource is busy or locked; trying again may work
  kResourceExhausted,   // disk or database full
  kIoError,
  kIncompatible,      // a file or plugin of a version this build does not support
  kDeadlineExceeded,  // a device did not answer in time
  kAborted,           // stopped on request (the operator's abort)
  kInternal,
};

const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // "invalid argument: <message>", or "ok".
  std::string ToString() const;

  // Returns a copy whose message is "<context>: <message>".
  Status WithContext(const std::string& context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgument(std::string m) {
  return {StatusCode::kInvalidArgument, std::move(m)};
}
inline Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
inline Status FailedPrecondition(std::string m) {
  return {StatusCode::kFailedPrecondition, std::move(m)};
}
inline Status Corrupt(std::string m) { return {StatusCode::kCorrupt, std::move(m)}; }
inline Status Unavailable(std::string m) { return {StatusCode::kUnavailable, std::move(m)}; }
inline Status Incompatible(std::string m) { return {StatusCode::kIncompatible, std::move(m)}; }
inline Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
inline Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }
inline Status Aborted(std::string m) { return {StatusCode::kAborted, std::move(m)}; }
inline Status DeadlineExceeded(std::string m) {
  return {StatusCode::kDeadlineExceeded, std::move(m)};
}

// Either a value or a non-ok Status. Accessing value() of an error is a bug (asserted).
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}        // NOLINT: implicit by design
  Result(Status status) : v_(std::move(status)) {  // NOLINT: implicit by design
    assert(!std::get<Status>(v_).ok() && "a Result built from a Status must be an error");
  }

  bool ok() const { return std::holds_alternative<T>(v_); }
  explicit operator bool() const { return ok(); }

  const T& value() const& {
    assert(ok());
    return std::get<T>(v_);
  }
  T& value() & {
    assert(ok());
    return std::get<T>(v_);
  }
  T&& value() && {
    assert(ok());
    return std::get<T>(std::move(v_));
  }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  // The error; Status::Ok() when a value is held.
  Status status() const { return ok() ? Status::Ok() : std::get<Status>(v_); }

 private:
  std::variant<T, Status> v_;
};

}  // namespace aex

// Returns the Status of `expr` from the enclosing function when it is an error.
#define AEX_RETURN_IF_ERROR(expr)              \
  do {                                         \
    ::aex::Status aex_status_ = (expr);        \
    if (!aex_status_.ok()) return aex_status_; \
  } while (0)
