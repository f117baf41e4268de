// Status and Result<T>: how every public trajrt call reports failure.
//
// trajrt never lets an exception escape its public API. A call that can fail
// returns a Status (code + human-readable message naming what is wrong) or a
// Result<T> holding either a value or a non-ok Status.
//
// Cost: an ok Status holds an empty std::string (no allocation); an error
// allocates its message. Status and Result are plain values: not shared,
// so no thread-safety concerns beyond those of the contained T.
#pragma once

#include <cassert>
#include <optional>
#include <ostream>
#include <string>
#include <utility>

#include "trajrt/export.h"

namespace trajrt {

enum class StatusCode {
  ok,
  invalid_argument,   // the caller passed something unusable (bad option, bad path)
  not_found,          // a named thing does not exist (file, agent type, tensor)
  io_error,           // the OS refused (open, stat, mmap)
  corrupt_model,      // the model file is malformed or internally inconsistent
  unsupported,        // well-formed but this build cannot run it (version, op kind)
  capacity_exceeded,  // the request does not fit the configured limits
  internal,           // a trajrt bug
};

// Stable lower-case name, e.g. "corrupt_model".
TRAJRT_API const char* status_code_name(StatusCode code);

class [[nodiscard]] TRAJRT_API Status {
 public:
  Status() = default;  // ok
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  static Status InvalidArgument(std::string m) { return {StatusCode::invalid_argument, std::move(m)}; }
  static Status NotFound(std::string m) { return {StatusCode::not_found, std::move(m)}; }
  static Status IoError(std::string m) { return {StatusCode::io_error, std::move(m)}; }
  static Status CorruptModel(std::string m) { return {StatusCode::corrupt_model, std::move(m)}; }
  static Status Unsupported(std::string m) { return {StatusCode::unsupported, std::move(m)}; }
  static Status CapacityExceeded(std::string m) { return {StatusCode::capacity_exceeded, std::move(m)}; }
  static Status Internal(std::string m) { return {StatusCode::internal, std::move(m)}; }

  bool ok() const { return code_ == StatusCode::ok; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // "corrupt_model: tensor 'x' ..." or "ok".
  std::string to_string() const;

  // Returns a copy whose message is "<context>: <message>" (code unchanged).
  Status with_context(const std::string& context) const;

 private:
  StatusCode code_ = StatusCode::ok;
  std::string message_;
};

inline std::ostream& operator<<(std::ostream& os, const Status& s) { return os << s.to_string(); }

// A value of type T or the Status saying why there is none. T may be move-only.
// Accessing value() of an error Result is a programming error (asserted).
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}         // NOLINT: implicit by design
  Result(Status status) : status_(std::move(status)) {  // NOLINT: implicit by design
    assert(!status_.ok() && "Result constructed from an ok Status without a value");
    if (status_.ok()) status_ = Status::Internal("Result built from ok Status without a value");
  }

  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }

  T& value() & {
    assert(ok());
    return *value_;
  }
  const T& value() const& {
    assert(ok());
    return *value_;
  }
  T&& value() && {
    assert(ok());
    return std::move(*value_);
  }

  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::optional<T> value_;
  Status status_;  // ok when value_ is set
};

}  // namespace trajrt

// Propagates a non-ok Status from the enclosing function.
#define TRAJRT_RETURN_IF_ERROR(expr)                 \
  do {                                               \
    ::trajrt::Status trajrt_status_ = (expr);        \
    if (!trajrt_status_.ok()) return trajrt_status_; \
  } while (0)
