# TRAJRT_SANITIZE=ON builds everything (libraries, tools, tests) with
# AddressSanitizer + UndefinedBehaviorSanitizer. Any report aborts the process
# (-fno-sanitize-recover=all) so CTest sees it as a failure.
option(TRAJRT_SANITIZE "Build with -fsanitize=address,undefined" OFF)

if(TRAJRT_SANITIZE)
  set(_trajrt_sanitize_flags
      -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_compile_options(${_trajrt_sanitize_flags})
  add_link_options(${_trajrt_sanitize_flags})
  # Debug checks on: assert() and TRAJRT_DCHECK (trajrt/dcheck.h) hold in this build
  # whatever the build type (RelWithDebInfo and Release add -DNDEBUG; the compile
  # options come after those flags, so -UNDEBUG wins).
  add_compile_options(-UNDEBUG)
  message(STATUS "trajrt: sanitizer build (address, undefined, debug checks on)")
endif()

# TRAJRT_SANITIZE_THREAD=ON builds everything with ThreadSanitizer (its own build
# dir; it cannot be combined with ASan). tools/test.sh builds only the threaded
# tests there (build-tsan/, see tests/hardening/).
option(TRAJRT_SANITIZE_THREAD "Build with -fsanitize=thread" OFF)

if(TRAJRT_SANITIZE_THREAD)
  if(TRAJRT_SANITIZE)
    message(FATAL_ERROR "TRAJRT_SANITIZE_THREAD cannot be combined with TRAJRT_SANITIZE")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
  message(STATUS "trajrt: sanitizer build (thread)")
endif()
