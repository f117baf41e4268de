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
        # The numeric contract is checked on every path the CPU has in the Release stage; the
        # sanitizer stage (-LE long) runs one path, the fastest the CPU has: avx512, or avx2
        # where there is no AVX-512 (tools/test.sh then stops excluding the label golden_avx2).
        # The op tests (tests/ops) cover each path's kernels under ASan at every tile size, and
        # three paths tripled its cost.
        set(labels golden)
        if(path STREQUAL "avx2")
          list(APPEND labels golden_avx2)
        elseif(path STREQUAL "scalar")
          list(APPEND labels golden_other_path_long)
        endif()
        # A path this CPU lacks is a skip, not a failure: check-golden exits 2 with this message
        # when it builds the predictor on that path. Any other exit 2 still fails.
        set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED convert_models LABELS "${labels}"
                             SKIP_REGULAR_EXPRESSION "kernel path '${path}' is not available on this CPU")
        if("${set}/${model}" IN_LIST TRAJRT_GOLDEN_PENDING)
          set_tests_properties(${name} PROPERTIES DISABLED TRUE)
        endif()
      endforeach()
    endforeach()
  endforeach()
endforeach()
