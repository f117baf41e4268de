# trajrt_enable_warnings(target): the warning set every trajrt target compiles
# cleanly with. Applied per target so third-party code is not affected.
function(trajrt_enable_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
endfunction()
