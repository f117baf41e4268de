# check-golden on every golden file of ../shared/trajectron/goldens*/ (offline, online and
# config variants), on every kernel path: one CTest per file and path, named
# golden.<set>.<model>.<file>.<path>. All of them are held to the one contract of
# tools/golden (exit 0). Directories that tests/golden_pending.txt lists are registered
# but disabled, so that the report shows what is still open.
set(TRAJRT_KERNEL_PATHS avx512 avx2 scalar)
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/golden_pending.txt TRAJRT_GOLDEN_PENDING REGEX "^goldens")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/golden_pending.txt)

foreach(set goldens goldens_online goldens_config)
  file(GLOB model_dirs LIST_DIRECTORIES true ${TRAJRT_SHARED_DIR}/trajectron/${set}/*)
  foreach(model_dir ${model_dirs})
    if(NOT IS_DIRECTORY ${model_dir})
      continue()
    endif()
    get_filename_component(model ${model_dir} NAME)
    file(GLOB golden_files ${model_dir}/*.json)
    list(FILTER golden_files EXCLUDE REGEX "/config\\.json$")
    foreach(golden ${golden_files})
      get_filename_component(stem ${golden} NAME_WE)
      foreach(path ${TRAJRT_KERNEL_PATHS})
        set(name golden.${set}.${model}.${stem}.${path})
        add_test(NAME ${name}
                 COMMAND trajrt check-golden --model ${TRAJRT_TEST_MODELS_DIR}/${model}.trajrt
                         --golden ${golden} --kernels ${path})
        # The numeric contract is checked on every path in the Release stage; the sanitizer
        # stage (-LE long) runs the avx512 path only: the op tests (tests/ops) cover each
        # path's kernels under ASan at every tile size, and three paths tripled its cost.
        set(labels golden)
        if(NOT path STREQUAL "avx512")
          list(APPEND labels golden_other_path_long)
        endif()
        set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED convert_models LABELS "${labels}")
        if("${set}/${model}" IN_LIST TRAJRT_GOLDEN_PENDING)
          set_tests_properties(${name} PROPERTIES DISABLED TRUE)
        endif()
      endforeach()
    endforeach()
  endforeach()
endforeach()
