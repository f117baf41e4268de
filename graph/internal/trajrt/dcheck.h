// TRAJRT_DCHECK(cond): an internal contract, checked in debug and sanitizer builds.
//
// For what must hold because an earlier stage already checked it (docs/error_policy.md):
// a rule the loader enforces on the file, re-read by create(); an index the planner
// produced. Never for caller data or the file's bytes: those get a Status.
// Off when NDEBUG is defined (Release); on in Debug and in the sanitizer build
// (cmake/TrajrtSanitize.cmake drops NDEBUG there), where a failure prints the
// condition and its place and aborts, so a test run sees it.
#pragma once

#include <cstdio>
#include <cstdlib>

#ifdef NDEBUG
// sizeof keeps the condition compiled (names checked) without evaluating it.
#define TRAJRT_DCHECK(cond) static_cast<void>(sizeof(static_cast<bool>(cond)))
#else
#define TRAJRT_DCHECK(cond) ((cond) ? static_cast<void>(0) : ::trajrt::detail::dcheck_failed(#cond, __FILE__, __LINE__))
#endif

namespace trajrt::detail {

[[noreturn]] inline void dcheck_failed(const char* cond, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: TRAJRT_DCHECK failed: %s\n", file, line, cond);
  std::abort();
}

}  // namespace trajrt::detail
