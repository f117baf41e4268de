// trajrt.Error: how a non-ok Status reaches Python. C++ code throws StatusError;
// the translator registered by register_errors() raises trajrt.Error with the
// StatusCode name in .code and the Status message in .message.
#pragma once

#include <pybind11/pybind11.h>

#include <utility>

#include "trajrt/status.h"

namespace trajrt::python {

struct StatusError {
  Status status;
};

// Raises (throws StatusError) when `s` is not ok.
inline void check(Status s) {
  if (!s.ok()) throw StatusError{std::move(s)};
}

template <typename T>
T take(Result<T> r) {
  if (!r.ok()) throw StatusError{r.status()};
  return std::move(r).value();
}

[[noreturn]] inline void invalid(std::string message) {
  throw StatusError{Status::InvalidArgument(std::move(message))};
}

void register_errors(pybind11::module_& m);

}  // namespace trajrt::python
