# Code generation from schema/trajrt.fbs (generated code is never committed):
#   ${CMAKE_BINARY_DIR}/generated/trajrt_generated.h   C++ (scoped enums, mutable accessors for tests)
#   ${CMAKE_BINARY_DIR}/python/trajrt/fb/*.py          Python, used by the converter
# Target trajrt_schema: link it to include the generated header.

set(TRAJRT_SCHEMA ${CMAKE_SOURCE_DIR}/schema/trajrt.fbs)
set(TRAJRT_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
set(TRAJRT_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
set(TRAJRT_GENERATED_HEADER ${TRAJRT_GENERATED_DIR}/trajrt_generated.h)
set(TRAJRT_PYTHON_STAMP ${TRAJRT_PYTHON_DIR}/trajrt_fb.stamp)

add_custom_command(
  OUTPUT ${TRAJRT_GENERATED_HEADER}
  COMMAND ${TRAJRT_FLATC} --cpp --scoped-enums --gen-mutable
          -o ${TRAJRT_GENERATED_DIR} ${TRAJRT_SCHEMA}
  DEPENDS ${TRAJRT_SCHEMA}
  COMMENT "flatc --cpp trajrt.fbs"
  VERBATIM)

# flatc --python writes one file per type; a stamp stands for all of them.
# The old package is removed first so a type deleted from the schema goes too.
add_custom_command(
  OUTPUT ${TRAJRT_PYTHON_STAMP}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${TRAJRT_PYTHON_DIR}/trajrt
  COMMAND ${TRAJRT_FLATC} --python -o ${TRAJRT_PYTHON_DIR} ${TRAJRT_SCHEMA}
  COMMAND ${CMAKE_COMMAND} -E touch ${TRAJRT_PYTHON_STAMP}
  DEPENDS ${TRAJRT_SCHEMA}
  COMMENT "flatc --python trajrt.fbs"
  VERBATIM)

add_custom_target(trajrt_schema_generate ALL
  DEPENDS ${TRAJRT_GENERATED_HEADER} ${TRAJRT_PYTHON_STAMP})

add_library(trajrt_schema INTERFACE)
target_include_directories(trajrt_schema INTERFACE ${TRAJRT_GENERATED_DIR})
target_link_libraries(trajrt_schema INTERFACE flatbuffers::flatbuffers)
add_dependencies(trajrt_schema trajrt_schema_generate)
