# TRAJRT_SANITIZE=ON builds everything (libraries, tools, tests) with
# AddressSanitizer + UndefinedBehaviorSanitizer. Any report aborts the process
# (-fno-sanitize-recover=all) so CTest sees it as a failure.
option(TRAJRT_SANITIZE "Build with -fsanitize=address,undefined" OFF)

if(TRAJRT_SANITIZE)
  set(_trajrt_sanitize_flags
      -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_compile_options(${_trajrt_sanitize_flags})
  add_link_options(${_trajrt_sanitize_flags})
  message(STATUS "trajrt: sanitizer build (address, undefined)")
endif()
