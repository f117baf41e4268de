# ${CMAKE_BINARY_DIR}/bin/trajrt-convert: the Python converter (converter/
# trajrt_convert) run with Debian's python3 and this build's generated code.
set(TRAJRT_CONVERTER_PYTHONPATH "${CMAKE_SOURCE_DIR}/converter:${TRAJRT_PYTHON_DIR}")
set(TRAJRT_CONVERT ${CMAKE_BINARY_DIR}/bin/trajrt-convert)
configure_file(${CMAKE_SOURCE_DIR}/cmake/trajrt-convert.in ${TRAJRT_CONVERT}
               @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE
                                GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
