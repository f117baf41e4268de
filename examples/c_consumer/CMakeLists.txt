# A standalone C program using the installed trajrt package through its C API
# (trajrt/trajrt.h); the library itself is C++, so the link uses the C++ runtime,
# which the imported target brings along.
#   cmake -S examples/c_consumer -B /tmp/c_consumer -DCMAKE_PREFIX_PATH=<trajrt prefix>
#   cmake --build /tmp/c_consumer && /tmp/c_consumer/c_consumer build/models/eth_vel.trajrt
cmake_minimum_required(VERSION 3.22)
project(trajrt_c_consumer LANGUAGES C CXX)

find_package(trajrt CONFIG REQUIRED)

add_executable(c_consumer main.c)
set_target_properties(c_consumer PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(c_consumer PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(c_consumer PRIVATE trajrt::trajrt)
