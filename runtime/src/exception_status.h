// The exception in flight as a Status (internal to runtime/).
//
// Entry points that promise a Status instead of exceptions (Predictor::create,
// OnlinePredictor::create, every C API call) end in
//   catch (...) { return detail::current_exception_status("what failed"); }
// A std::bad_alloc (a table or the arena that cannot be allocated) and a
// std::system_error (std::thread failing to start a decoder thread) become
// Status::Internal naming `context` and the cause. Building that message may itself
// fail when memory is out; the Status then has the code and an empty message, which
// allocates nothing. Call it only from inside a catch handler.
#pragma once

#include <exception>
#include <new>
#include <string>
#include <system_error>

#include "trajrt/status.h"

namespace trajrt::detail {

inline Status internal_status(const char* context, const char* cause) noexcept {
  try {
    return Status::Internal(std::string(context) + ": " + cause);
  } catch (...) {
    return Status(StatusCode::internal, std::string());
  }
}

inline Status current_exception_status(const char* context) noexcept {
  try {
    throw;
  } catch (const std::bad_alloc&) {
    return internal_status(context, "out of memory");
  } catch (const std::system_error& e) {
    return internal_status(context, e.what());  // e.g. "Resource temporarily unavailable" from std::thread
  } catch (const std::exception& e) {
    return internal_status(context, e.what());
  } catch (...) {
    return internal_status(context, "unknown exception");
  }
}

}  // namespace trajrt::detail
