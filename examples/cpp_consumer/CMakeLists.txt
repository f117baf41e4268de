# A standalone program using the installed trajrt package through its C++ API:
#   cmake -S examples/cpp_consumer -B /tmp/cpp_consumer -DCMAKE_PREFIX_PATH=<trajrt prefix>
#   cmake --build /tmp/cpp_consumer && /tmp/cpp_consumer/cpp_consumer build/models/eth_vel.trajrt
cmake_minimum_required(VERSION 3.22)
project(trajrt_cpp_consumer LANGUAGES CXX)

find_package(trajrt CONFIG REQUIRED)

add_executable(cpp_consumer main.cpp)
target_compile_features(cpp_consumer PRIVATE cxx_std_17)
target_link_libraries(cpp_consumer PRIVATE trajrt::trajrt)
