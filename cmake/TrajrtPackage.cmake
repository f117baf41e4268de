# The installable trajrt package (`cmake --install build --prefix P`):
#
#   P/include/trajrt/*.h               public C++ headers, the C API (trajrt.h),
#                                      version.h and the flatc-generated
#                                      trajrt_generated.h (model.h includes it)
#   P/lib/libtrajrt.so, libtrajrt.a    one library, shared and static
#   P/lib/cmake/trajrt/                find_package(trajrt CONFIG): trajrt::trajrt
#   P/lib/pkgconfig/trajrt.pc          pkg-config --cflags --libs trajrt
#   P/bin/trajrt, P/bin/trajrt-convert the command-line tools
#   P/share/trajrt/python/             the converter (trajrt_convert) + generated
#                                      FlatBuffers Python code (trajrt/fb)
#   P/share/trajrt/schema/trajrt.fbs   the model format
#
# The library is linked from the objects of the component libraries
# (trajrt_graph, trajrt_kernels, trajrt_runtime), so every translation unit is
# compiled once, with its own flags (the kernels' per-file ISA flags included);
# the components are therefore built position independent. Include after the
# components' add_subdirectory().
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
find_package(Threads REQUIRED)

# trajrt/version.h: the version macros (C and C++), from project(trajrt VERSION ...).
configure_file(${CMAKE_SOURCE_DIR}/cmake/version.h.in ${TRAJRT_GENERATED_DIR}/trajrt/version.h @ONLY)

set(TRAJRT_COMPONENT_LIBRARIES trajrt_graph trajrt_kernels trajrt_runtime)
set_target_properties(${TRAJRT_COMPONENT_LIBRARIES} PROPERTIES POSITION_INDEPENDENT_CODE ON)
# -fPIC alone would make every non-inline function interposable and stop GCC from
# inlining across them; trajrt does not support interposing its own symbols.
foreach(component IN LISTS TRAJRT_COMPONENT_LIBRARIES)
  target_compile_options(${component} PRIVATE -fno-semantic-interposition)
endforeach()

set(_trajrt_objects)
foreach(component IN LISTS TRAJRT_COMPONENT_LIBRARIES)
  list(APPEND _trajrt_objects $<TARGET_OBJECTS:${component}>)
endforeach()

add_library(trajrt_shared SHARED ${_trajrt_objects})
add_library(trajrt_static STATIC ${_trajrt_objects})
# ABI: unstable while the major version is 0, so the soname carries major.minor.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(_trajrt_soversion ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
else()
  set(_trajrt_soversion ${PROJECT_VERSION_MAJOR})
endif()
set_target_properties(trajrt_shared PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${_trajrt_soversion})
foreach(lib trajrt_shared trajrt_static)
  set_target_properties(${lib} PROPERTIES
    OUTPUT_NAME trajrt
    EXPORT_NAME ${lib}
    ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
  target_include_directories(${lib} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/graph/include>
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/runtime/include>
    $<BUILD_INTERFACE:${TRAJRT_GENERATED_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${lib} PUBLIC flatbuffers::flatbuffers Threads::Threads)
  add_dependencies(${lib} trajrt_schema_generate)
endforeach()
add_library(trajrt::trajrt_shared ALIAS trajrt_shared)
add_library(trajrt::trajrt_static ALIAS trajrt_static)

# ------------------------------------------------------------------ install
install(TARGETS trajrt_shared trajrt_static EXPORT trajrtTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS trajrt RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Every header under graph/include and runtime/include is public.
install(DIRECTORY ${CMAKE_SOURCE_DIR}/graph/include/ ${CMAKE_SOURCE_DIR}/runtime/include/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h")
# model.h includes "trajrt_generated.h": beside it, the quoted include finds it.
install(FILES ${TRAJRT_GENERATED_HEADER} ${TRAJRT_GENERATED_DIR}/trajrt/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/trajrt)

set(TRAJRT_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/trajrt)
install(EXPORT trajrtTargets NAMESPACE trajrt:: DESTINATION ${TRAJRT_CMAKE_INSTALL_DIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/trajrtConfig.cmake.in
  ${CMAKE_BINARY_DIR}/package/trajrtConfig.cmake
  INSTALL_DESTINATION ${TRAJRT_CMAKE_INSTALL_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/package/trajrtConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/package/trajrtConfig.cmake
              ${CMAKE_BINARY_DIR}/package/trajrtConfigVersion.cmake
        DESTINATION ${TRAJRT_CMAKE_INSTALL_DIR})

file(RELATIVE_PATH TRAJRT_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" TRAJRT_PC_TO_PREFIX "${TRAJRT_PC_TO_PREFIX}")
configure_file(${CMAKE_SOURCE_DIR}/cmake/trajrt.pc.in ${CMAKE_BINARY_DIR}/package/trajrt.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/package/trajrt.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The converter: the Python package, the generated FlatBuffers code, the schema
# (the converter's fallback for regenerating that code) and the bin/ wrapper.
set(TRAJRT_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/trajrt/python)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/converter/trajrt_convert ${TRAJRT_PYTHON_DIR}/trajrt
        DESTINATION ${TRAJRT_PYTHON_INSTALL_DIR}
        PATTERN __pycache__ EXCLUDE
        PATTERN "*.pyc" EXCLUDE)
install(FILES ${TRAJRT_SCHEMA} DESTINATION ${CMAKE_INSTALL_DATADIR}/trajrt/schema)
file(RELATIVE_PATH TRAJRT_BIN_TO_PYTHON /${CMAKE_INSTALL_BINDIR} /${TRAJRT_PYTHON_INSTALL_DIR})
configure_file(${CMAKE_SOURCE_DIR}/cmake/trajrt-convert-installed.in
               ${CMAKE_BINARY_DIR}/package/trajrt-convert @ONLY)
install(PROGRAMS ${CMAKE_BINARY_DIR}/package/trajrt-convert DESTINATION ${CMAKE_INSTALL_BINDIR})
