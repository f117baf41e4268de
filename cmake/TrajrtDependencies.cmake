# Every third-party package trajrt uses, found once here (Debian 12 packages,
# installed by tools/bootstrap.sh).

find_package(FlatBuffers REQUIRED CONFIG)   # flatbuffers::flatbuffers, flatbuffers::flatc
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(Eigen3 3.4 REQUIRED CONFIG NO_MODULE)
find_package(GTest REQUIRED CONFIG)
find_package(benchmark REQUIRED CONFIG)
find_package(CLI11 2 REQUIRED CONFIG)         # CLI11::CLI11, the trajrt command's argument parser

# Debian's xsimd 8 config makes xsimd link a target `xtl` that Debian does not
# ship (xsimd only needs it for optional xtl::xcomplex support). An empty
# interface target satisfies the reference.
if(NOT TARGET xtl)
  add_library(xtl INTERFACE)
endif()
find_package(xsimd 8 REQUIRED CONFIG)

if(TARGET flatbuffers::flatc)
  set(TRAJRT_FLATC flatbuffers::flatc)
else()
  find_program(TRAJRT_FLATC flatc REQUIRED)
endif()
