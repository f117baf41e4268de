# Tests. Everything that reads a converted model requires the `convert_models`
# fixture, which fills ${CMAKE_BINARY_DIR}/models from ${TRAJRT_SHARED_DIR}.
include(GoogleTest)

set(TRAJRT_TEST_MODELS_DIR ${CMAKE_BINARY_DIR}/models)

add_test(NAME convert_models
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/convert_all.sh ${CMAKE_BINARY_DIR} ${TRAJRT_SHARED_DIR})
set_tests_properties(convert_models PROPERTIES FIXTURES_SETUP convert_models TIMEOUT 900 LABELS converter)

# trajrt_gtest(name SOURCES... [MODELS] [LONG_TESTS FILTER]): one GoogleTest
# executable; MODELS makes each of its tests require the convert_models fixture.
# LONG_TESTS (a --gtest_filter pattern) names the tests that take minutes under the
# sanitizers: their label is `unit_long` (still selected by `ctest -L unit`, a regex),
# which the sanitizer stage of tools/test.sh leaves out with `-LE long` (the Release
# stage runs every test). One label: a list does not survive gtest_discover_tests.
function(trajrt_gtest name)
  cmake_parse_arguments(ARG "MODELS" "LONG_TESTS" "SOURCES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE trajrt_graph GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE TRAJRT_TEST_MODELS_DIR="${TRAJRT_TEST_MODELS_DIR}")
  trajrt_enable_warnings(${name})
  set(fixtures)
  if(ARG_MODELS)
    set(fixtures FIXTURES_REQUIRED convert_models)
  endif()
  # PRE_TEST: list the tests when ctest runs, so building never runs test code.
  if(ARG_LONG_TESTS)
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST TEST_FILTER "-${ARG_LONG_TESTS}"
                         PROPERTIES LABELS unit ${fixtures})
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST TEST_FILTER "${ARG_LONG_TESTS}"
                         PROPERTIES LABELS unit_long ${fixtures})
  else()
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit ${fixtures})
  endif()
endfunction()

# Every C and C++ source is formatted with .clang-format (tools/format.sh rewrites them).
add_test(NAME format COMMAND ${PROJECT_SOURCE_DIR}/tools/format.sh --check)
set_tests_properties(format PROPERTIES LABELS lint)

trajrt_gtest(status_test SOURCES graph/status_test.cpp)
trajrt_gtest(model_loader_test SOURCES graph/model_loader_test.cpp MODELS)
trajrt_gtest(op_validation_test SOURCES graph/op_validation_test.cpp MODELS)
trajrt_gtest(validate_roles_test SOURCES graph/validate_roles_test.cpp MODELS)
trajrt_gtest(model_budget_test SOURCES graph/model_budget_test.cpp MODELS)
trajrt_gtest(graph_flops_test SOURCES graph/graph_flops_test.cpp MODELS)
trajrt_gtest(tensor_dump_test SOURCES graph/tensor_dump_test.cpp MODELS)
trajrt_gtest(inspect_test SOURCES graph/inspect_test.cpp MODELS)

# The CLI: help, inspect of the optional encoder parts, exit code 2 for unusable input.
add_test(NAME cli.help COMMAND trajrt --help)
set_tests_properties(cli.help PROPERTIES PASS_REGULAR_EXPRESSION "inspect")
add_test(NAME cli.inspect_help COMMAND trajrt inspect --help)
set_tests_properties(cli.inspect_help PROPERTIES PASS_REGULAR_EXPRESSION "usage: trajrt inspect")
add_test(NAME cli.inspect_map_encoder COMMAND trajrt inspect ${TRAJRT_TEST_MODELS_DIR}/int_ee_me.trajrt)
set_tests_properties(cli.inspect_map_encoder PROPERTIES
  FIXTURES_REQUIRED convert_models
  PASS_REGULAR_EXPRESSION "Conv2d 'VEHICLE/map_encoder/convs\\.0'[^\n]*\n *in: *map_patch[^\n]*\\(MapPatch\\)")
add_test(NAME cli.inspect_robot_future COMMAND trajrt inspect ${TRAJRT_TEST_MODELS_DIR}/robot.trajrt)
set_tests_properties(cli.inspect_robot_future PROPERTIES
  FIXTURES_REQUIRED convert_models
  PASS_REGULAR_EXPRESSION "LSTM 'robot_future_encoder' \\([^)]*bidirectional[^\n]*\n *in: *[^\n]*\\(RobotFuture\\)")
add_test(NAME cli.inspect_rewrites COMMAND trajrt inspect ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt)
set_tests_properties(cli.inspect_rewrites PROPERTIES
  FIXTURES_REQUIRED convert_models
  PASS_REGULAR_EXPRESSION "rewrite at load: skip Linear \\[2\\]: log_pis of a one-component GMM[^\n]*\n *rewrite at load: fuse Linear \\[3\\], \\[4\\], \\[5\\] on h_next[^\n]*\n *rewrite at load: hoist W_ih\\*\\[z, x\\] of GRUCell")
add_test(NAME cli.inspect_json COMMAND trajrt inspect --json ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt)
set_tests_properties(cli.inspect_json PROPERTIES
  FIXTURES_REQUIRED convert_models PASS_REGULAR_EXPRESSION "\"prediction_horizon\": 12")
# The model's options in words (graph/src/inspect.cpp describe_*_options) on the released
# models: each listed line must appear, in this order (tests/cli/expect_lines.sh).
function(trajrt_cli_lines_test name)
  add_test(NAME cli.${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_lines.sh ${ARGN})
  set_tests_properties(cli.${name} PROPERTIES FIXTURES_REQUIRED convert_models)
endfunction()
trajrt_cli_lines_test(inspect_options_robot
  "options" "  agent types: VEHICLE predicted (PEDESTRIAN a neighbour only)"
  "  latent: N=1 x K=25 (25 joint modes)" "  history: up to 8 steps before t (4 s), at least 1"
  "  horizon: 6 steps (3 s)" "  edge encoding: yes" "  edge state combine: sum" "  edge influence: attention"
  "  dynamic edges: yes (addition filter [0.25, 0.5, 0.75, 1], removal filter [1, 0])" "  p(z|x): MLP, hidden 32"
  "  decoder: GRU, hidden 128, GMM of 1 component"
  "  robot future: the VEHICLE robot's next 6 steps (VEHICLE: bidirectional LSTM, hidden 32, each step fed to the decoder)"
  "agent VEHICLE" "  dynamics: Unicycle (distribution true), limits max_a 4"
  "  map encoder: 3x100x100 patch around the agent, turned by its heading (state 6), 4 convolutions (channels [10, 20, 10, 1], kernels [5, 5, 5, 3], strides [2, 2, 1, 1]) to 32"
  "graph encoder 'VEHICLE/encoder'" "graph decoder_step 'VEHICLE/decoder_step'"
  -- $<TARGET_FILE:trajrt> inspect ${TRAJRT_TEST_MODELS_DIR}/robot.trajrt)
trajrt_cli_lines_test(inspect_options_int_ee_me
  "  agent types: VEHICLE, PEDESTRIAN predicted" "  robot future: none"
  "agent VEHICLE" "  dynamics: Unicycle (distribution true)" "  map encoder: 3x100x100 patch"
  "graph encoder 'VEHICLE/encoder'" "graph dynamics initializer 'VEHICLE/unicycle_initializer'"
  "agent PEDESTRIAN" "  dynamics: SingleIntegrator (distribution true)" "  map encoder: none"
  "graph encoder 'PEDESTRIAN/encoder'" "graph decoder_initial 'PEDESTRIAN/decoder_initial'"
  "graph decoder_step 'PEDESTRIAN/decoder_step'"
  -- $<TARGET_FILE:trajrt> inspect ${TRAJRT_TEST_MODELS_DIR}/int_ee_me.trajrt)
trajrt_cli_lines_test(inspect_options_eth_vel
  "  agent types: PEDESTRIAN predicted" "  latent: N=1 x K=25 (25 joint modes)"
  "  history: up to 7 steps before t (2.8 s), at least 1" "  horizon: 12 steps (4.8 s)"
  "  edge state combine: sum" "  edge influence: attention" "  p(z|x): MLP, hidden 32" "  robot future: none"
  "agent PEDESTRIAN" "  dynamics: SingleIntegrator (distribution false)" "  map encoder: none"
  -- $<TARGET_FILE:trajrt> inspect ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt)
# The config variants' options in words (goldens_config, converted by convert_all.sh).
trajrt_cli_lines_test(inspect_options_ped_n2k5 "  latent: N=2 x K=5 (25 joint modes)"
  -- $<TARGET_FILE:trajrt> inspect ${TRAJRT_TEST_MODELS_DIR}/ped_n2k5.trajrt)
trajrt_cli_lines_test(inspect_options_ped_birnn "  edge influence: bi-rnn"
  -- $<TARGET_FILE:trajrt> inspect ${TRAJRT_TEST_MODELS_DIR}/ped_birnn.trajrt)
trajrt_cli_lines_test(inspect_options_ped_pv_linear "  dynamics: Linear (distribution true)"
  -- $<TARGET_FILE:trajrt> inspect ${TRAJRT_TEST_MODELS_DIR}/ped_pv_linear.trajrt)
trajrt_cli_lines_test(inspect_options_ped_k12_pzxnull "  latent: N=1 x K=12 (12 joint modes)" "  p(z|x): linear in x"
  -- $<TARGET_FILE:trajrt> inspect ${TRAJRT_TEST_MODELS_DIR}/ped_k12_pzxnull.trajrt)
trajrt_cli_lines_test(inspect_options_json
  "\"options\": {" "\"agent types\": \"VEHICLE predicted (PEDESTRIAN a neighbour only)\","
  "\"latent\": \"N=1 x K=25 (25 joint modes)\"," "\"edge influence\": \"attention\","
  "\"robot future\": \"the VEHICLE robot's next 6 steps (VEHICLE: bidirectional LSTM" "\"joint_latent_modes\": 25,"
  "\"node_type\": \"VEHICLE\"" "\"options\": {" "\"dynamics\": \"Unicycle (distribution true)"
  "\"map encoder\": \"3x100x100 patch"
  -- $<TARGET_FILE:trajrt> inspect --json ${TRAJRT_TEST_MODELS_DIR}/robot.trajrt)
# Exit code 2 (not 1, not a crash) for a missing file, a non-model file, an unknown command.
function(trajrt_cli_exit2_test name)
  add_test(NAME cli.exit2_${name} COMMAND sh -c "\"$0\" \"$@\"; test $? -eq 2" $<TARGET_FILE:trajrt> ${ARGN})
endfunction()
trajrt_cli_exit2_test(missing_file inspect /nonexistent.trajrt)
trajrt_cli_exit2_test(not_a_model inspect ${CMAKE_CURRENT_SOURCE_DIR}/convert_all.sh)
trajrt_cli_exit2_test(no_file inspect)
trajrt_cli_exit2_test(unknown_command no-such-command)

# Converter unit tests (Python), when present.
file(GLOB TRAJRT_CONVERTER_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/converter/test_*.py)
if(TRAJRT_CONVERTER_TESTS)
  add_test(NAME converter_python
           COMMAND ${TRAJRT_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/converter -v)
  set_tests_properties(converter_python PROPERTIES
    ENVIRONMENT "PYTHONPATH=${TRAJRT_CONVERTER_PYTHONPATH};TRAJRT_BUILD_DIR=${CMAKE_BINARY_DIR};TRAJRT_SHARED_DIR=${TRAJRT_SHARED_DIR}"
    FIXTURES_REQUIRED convert_models
    LABELS converter
    TIMEOUT 900)
endif()

# The ONNX exports run with onnxruntime-node vs the goldens and vs trajrt (bench --dump-inputs).
# Skipped (exit 77) when node or onnxruntime-node (${CMAKE_BINARY_DIR}/ort/node_modules, which
# tools/ort_install.sh installs at the pinned version; tools/test.sh and bench/side_by_side.sh
# call it) is missing. Nothing is downloaded at build time.
add_test(NAME converter_onnxruntime
         COMMAND ${TRAJRT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/converter/onnx_runtime_check.py)
set_tests_properties(converter_onnxruntime PROPERTIES
  ENVIRONMENT "PYTHONPATH=${TRAJRT_CONVERTER_PYTHONPATH};TRAJRT_BUILD_DIR=${CMAKE_BINARY_DIR};TRAJRT_SHARED_DIR=${TRAJRT_SHARED_DIR}"
  FIXTURES_REQUIRED convert_models
  SKIP_RETURN_CODE 77
  LABELS converter
  TIMEOUT 600)

# Runtime, data and golden tests: they also link the runtime and the tools'
# libraries, and read ../shared (TRAJRT_SHARED_DIR) directly.
function(trajrt_runtime_gtest name)
  trajrt_gtest(${name} SOURCES ${ARGN} MODELS)
  target_link_libraries(${name} PRIVATE trajrt_runtime trajrt_golden trajrt_data)
  target_compile_definitions(${name} PRIVATE TRAJRT_SHARED_DIR="${TRAJRT_SHARED_DIR}")
endfunction()

trajrt_runtime_gtest(arena_planner_test graph/arena_planner_test.cpp)
trajrt_runtime_gtest(golden_test runtime/golden_test.cpp)
trajrt_runtime_gtest(bf16_predictor_test runtime/bf16_predictor_test.cpp)
trajrt_runtime_gtest(no_allocation_test runtime/no_allocation_test.cpp)
target_include_directories(no_allocation_test PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)  # the deadline's tick clock
trajrt_runtime_gtest(predictor_input_errors_test runtime/predictor_input_errors_test.cpp)
trajrt_runtime_gtest(decoder_bindings_test runtime/decoder_bindings_test.cpp)
trajrt_runtime_gtest(prediction_outputs_test runtime/prediction_outputs_test.cpp)
trajrt_runtime_gtest(edge_combine_test runtime/edge_combine_test.cpp)
trajrt_runtime_gtest(neighbor_grid_test runtime/neighbor_grid_test.cpp)
trajrt_runtime_gtest(eth_ucy_reader_test data/eth_ucy_reader_test.cpp)
trajrt_runtime_gtest(trajectron_pickle_reader_test data/trajectron_pickle_reader_test.cpp)
trajrt_runtime_gtest(scene_model_check_test data/scene_model_check_test.cpp)
target_link_libraries(scene_model_check_test PRIVATE trajrt_eval)

include(${CMAKE_CURRENT_SOURCE_DIR}/golden_suite.cmake)

# check-golden's exit codes: 0 within tolerance, 2 unusable input.
add_test(NAME cli.check_golden_eth_vel
         COMMAND trajrt check-golden --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                 --golden ${TRAJRT_SHARED_DIR}/trajectron/goldens/eth_vel/eth_test_biwi_eth.json --json)
set_tests_properties(cli.check_golden_eth_vel PROPERTIES FIXTURES_REQUIRED convert_models
                     PASS_REGULAR_EXPRESSION "\"ok\":true")
trajrt_cli_exit2_test(check_golden_missing check-golden --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                      --golden /nonexistent.json)
# A golden of another model fails the check (exit 1), it does not crash.
add_test(NAME cli.check_golden_wrong_model
         COMMAND sh -c "\"$0\" \"$@\"; test $? -eq 1" $<TARGET_FILE:trajrt> check-golden
                 --model ${TRAJRT_TEST_MODELS_DIR}/hotel_vel.trajrt
                 --golden ${TRAJRT_SHARED_DIR}/trajectron/goldens/eth_vel/eth_test_biwi_eth.json)
set_tests_properties(cli.check_golden_wrong_model PROPERTIES FIXTURES_REQUIRED convert_models)
# A Unicycle golden without its float64 twins is unusable input (exit 2), offline and online.
foreach(golden goldens/int_ee/synA_curve goldens_online/int_ee/synA_intersection)
  string(REPLACE "/" "_" name ${golden})
  add_test(NAME cli.check_golden_without_f64_${name}
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_golden_without_f64.sh ${TRAJRT_PYTHON}
                   $<TARGET_FILE:trajrt> ${TRAJRT_TEST_MODELS_DIR}/int_ee.trajrt
                   ${TRAJRT_SHARED_DIR}/trajectron/${golden}.json)
  set_tests_properties(cli.check_golden_without_f64_${name} PROPERTIES FIXTURES_REQUIRED convert_models)
endforeach()
add_test(NAME cli.predict_json
         COMMAND trajrt predict --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                 --data ${TRAJRT_SHARED_DIR}/trajectron/raw/eth/test/biwi_eth.txt --t 137 --json)
set_tests_properties(cli.predict_json PROPERTIES FIXTURES_REQUIRED convert_models
                     PASS_REGULAR_EXPRESSION "^\\{\"agents\":\\[\\{\"id\":\"41\"")
add_test(NAME cli.predict_prune_topk
         COMMAND trajrt predict --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                 --data ${TRAJRT_SHARED_DIR}/trajectron/raw/eth/test/biwi_eth.txt --t 137 --prune-topk 2 --json)
set_tests_properties(cli.predict_prune_topk PROPERTIES FIXTURES_REQUIRED convert_models
                     PASS_REGULAR_EXPRESSION "\"dropped_mass\":[0-9.e-]+,\"id\":\"41\",\"kept_modes\":2,(\"latent_pz\":[^\n]*)?\"ml\":[^\n]*\"traj\":null")
trajrt_cli_exit2_test(predict_bad_prune_mass predict --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                      --data ${TRAJRT_SHARED_DIR}/trajectron/raw/eth/test/biwi_eth.txt --t 137 --prune-mass 1.5)
trajrt_cli_exit2_test(predict_bad_derivative predict --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                      --data ${TRAJRT_SHARED_DIR}/trajectron/raw/eth/test/biwi_eth.txt --t 137 --derivative future)
trajrt_cli_exit2_test(predict_missing_data predict --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                      --data /nonexistent.txt --t 3)

# Evaluation: grid mode, KDE, and the published ML numbers of the 10 released models.
# univ and zara2 hold 88 % of the node-timesteps: their four models are the long ones
# (ASan + UBSan runs this test 13x slower than Release: ~42 CPU-minutes for those four);
# hotel's two (1 min each) are long too: the sanitizer stage runs the table code on eth.
trajrt_runtime_gtest(gmm_mode_test eval/gmm_mode_test.cpp)
trajrt_runtime_gtest(kde_test eval/kde_test.cpp)
trajrt_runtime_gtest(eth_ucy_ml_test eval/eth_ucy_ml_test.cpp LONG_TESTS "*/hotel_*:*/univ_*:*/zara1_*:*/zara2_*")
target_link_libraries(gmm_mode_test PRIVATE trajrt_eval)
target_link_libraries(kde_test PRIVATE trajrt_eval)
target_link_libraries(eth_ucy_ml_test PRIVATE trajrt_eval)
# The evaluation from Trajectron++'s processed .pkl environments against the raw files.
trajrt_runtime_gtest(pickle_vs_raw_eval_test eval/pickle_vs_raw_eval_test.cpp
                     LONG_TESTS "*/eth_attention_radius_3:*/hotel_*:*/univ_*:*/zara1_*:*/zara2_*")  # 1-3 min each under ASan
target_link_libraries(pickle_vs_raw_eval_test PRIVATE trajrt_eval)
add_test(NAME cli.eval_json_hotel_ml
         COMMAND trajrt eval --model ${TRAJRT_TEST_MODELS_DIR}/hotel_vel.trajrt
                 --data ${TRAJRT_SHARED_DIR}/trajectron/raw/hotel/test --derivative central --metrics ml --json)
# Long under ASan (70 s): the sanitizer stage runs the same evaluation code in cli.eval_pickle_eth_ml.
set_tests_properties(cli.eval_json_hotel_ml PROPERTIES FIXTURES_REQUIRED convert_models LABELS cli_long
                     PASS_REGULAR_EXPRESSION "\\{\"ml_ade\":0\\.21[0-9]*,\"ml_ade_se\":[^}]*\"n\":1197\\}")
# Trajectron++'s processed environment: the published eth ML numbers (0.7082, 1.6596)
# from the .pkl with no --derivative; --derivative with a .pkl, or a --scene it lacks, is a usage error.
add_test(NAME cli.eval_pickle_eth_ml
         COMMAND trajrt eval --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                 --data ${TRAJRT_SHARED_DIR}/trajectron/processed/eth_test.pkl --metrics ml --json)
set_tests_properties(cli.eval_pickle_eth_ml PROPERTIES FIXTURES_REQUIRED convert_models
                     PASS_REGULAR_EXPRESSION "\\{\"ml_ade\":0\\.708(1[5-9]|2[0-4])[0-9]*,\"ml_ade_se\":[0-9.e-]+,\"ml_fde\":1\\.659(5[5-9]|6[0-4])[0-9]*,[^}]*\"n\":364\\}")
add_test(NAME cli.predict_pickle_json
         COMMAND trajrt predict --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                 --data ${TRAJRT_SHARED_DIR}/trajectron/processed/eth_test.pkl --t 137 --json)
set_tests_properties(cli.predict_pickle_json PROPERTIES FIXTURES_REQUIRED convert_models
                     PASS_REGULAR_EXPRESSION "^\\{\"agents\":\\[\\{\"id\":\"41\"")
trajrt_cli_exit2_test(eval_pickle_derivative eval --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                      --data ${TRAJRT_SHARED_DIR}/trajectron/processed/eth_test.pkl --derivative central)
trajrt_cli_exit2_test(predict_pickle_derivative predict --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                      --data ${TRAJRT_SHARED_DIR}/trajectron/processed/eth_test.pkl --t 137 --derivative central)
trajrt_cli_exit2_test(predict_pickle_no_such_scene predict --model ${TRAJRT_TEST_MODELS_DIR}/univ_vel.trajrt
                      --data ${TRAJRT_SHARED_DIR}/trajectron/processed/univ_test.pkl --t 137 --scene 2)
trajrt_cli_exit2_test(eval_bad_metric eval --model ${TRAJRT_TEST_MODELS_DIR}/hotel_vel.trajrt
                      --data ${TRAJRT_SHARED_DIR}/trajectron/raw/hotel/test --derivative central --metrics xyz)

# Kernel paths against the scalar reference.
trajrt_gtest(kernel_paths_test SOURCES kernels/kernel_paths_test.cpp)
# Each op kind on each kernel path, run alone by the op runner (tests/ops/op_runner.h).
trajrt_gtest(op_test SOURCES ops/linear_op_test.cpp ops/lstm_op_test.cpp ops/gru_cell_op_test.cpp
             ops/additive_attention_op_test.cpp ops/conv2d_op_test.cpp ops/elementwise_and_shape_ops_test.cpp)
target_link_libraries(kernel_paths_test PRIVATE trajrt_kernels)
trajrt_gtest(bf16_kernel_test SOURCES kernels/bf16_kernel_test.cpp)
target_link_libraries(bf16_kernel_test PRIVATE trajrt_kernels)
add_test(NAME cli.plot_svg
         COMMAND sh -c "\"$0\" plot --model \"$1\" --data \"$2\" --t 137 -o \"$3\" && grep -q '<polyline' \"$3\""
                 $<TARGET_FILE:trajrt> ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                 ${TRAJRT_SHARED_DIR}/trajectron/raw/eth/test/biwi_eth.txt ${CMAKE_CURRENT_BINARY_DIR}/eth_137.svg)
set_tests_properties(cli.plot_svg PROPERTIES FIXTURES_REQUIRED convert_models)
# The example vehicle scene (examples/vehicle_scene): made by its script, predicted by the
# robot model (`trajrt predict --json`: the three other cars, not the ego) and drawn by
# `trajrt plot` with the three map layers under the vehicle boxes and the ego; then the
# figure the README shows must be what run.sh draws now (same_figure.py: equal up to 0.05 px).
add_test(NAME examples.vehicle_scene
         COMMAND sh -c "\"$0\" \"$1\" \"$2\" && p=\"$1/vehicle_scene/prediction.json\" &&
                        grep -q '\"id\":\"car-west\"' \"$p\" && grep -q '\"id\":\"car-brakes\"' \"$p\" &&
                        grep -q '\"id\":\"car-turns\"' \"$p\" && ! grep -q '\"id\":\"ego\"' \"$p\" &&
                        grep -q '<path id=\"map-layer-2\" fill=\"[^\"]*\" fill-opacity=\"0.45\" d=\"M' \"$2\" &&
                        test $(grep -c '<polygon' \"$2\") -eq 4 && grep -q '>ego</text>' \"$2\" &&
                        grep -q '>lane divider</text>' \"$2\""
                 ${CMAKE_SOURCE_DIR}/examples/vehicle_scene/run.sh ${CMAKE_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/vehicle_scene_t8.svg)
set_tests_properties(examples.vehicle_scene PROPERTIES FIXTURES_REQUIRED convert_models
                     FIXTURES_SETUP vehicle_scene_figure)
add_test(NAME examples.vehicle_scene_figure_current
         COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/examples/vehicle_scene/same_figure.py
                 ${CMAKE_SOURCE_DIR}/docs/results/vehicle_scene_t8.svg ${CMAKE_CURRENT_BINARY_DIR}/vehicle_scene_t8.svg)
set_tests_properties(examples.vehicle_scene_figure_current PROPERTIES FIXTURES_REQUIRED vehicle_scene_figure)
# A JSON scene without a map (the ETH test scene): the same drawing as the raw file, no map layers.
add_test(NAME cli.plot_json_scene
         COMMAND sh -c "\"$0\" plot --model \"$1\" --data \"$2\" --t 7 -o \"$3\" && grep -q '<polyline' \"$3\" &&
                        ! grep -q 'map-layer' \"$3\""
                 $<TARGET_FILE:trajrt> ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/eth_t137_scene.json ${CMAKE_CURRENT_BINARY_DIR}/eth_t137_json.svg)
set_tests_properties(cli.plot_json_scene PROPERTIES FIXTURES_REQUIRED convert_models)
trajrt_cli_exit2_test(plot_json_derivative plot --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                      --data ${CMAKE_CURRENT_SOURCE_DIR}/data/eth_t137_scene.json --t 7 -o ${CMAKE_CURRENT_BINARY_DIR}/plot_json_derivative.svg
                      --derivative causal)
add_test(NAME cli.bench_json
         COMMAND trajrt bench --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt --agents 4 --output modes
                 --iterations 5 --threads 2 --json)
set_tests_properties(cli.bench_json PROPERTIES FIXTURES_REQUIRED convert_models
                     PASS_REGULAR_EXPRESSION "\"median_us\":[0-9.e+]+,\"p99_us\":[^}]*\"agents\":4,\"threads\":2,\"kernel_path\"")
# bench's per-call CPU time: every thread's own clock (tools/cli/thread_cpu_clocks.h).
trajrt_gtest(thread_cpu_clocks_test SOURCES cli/thread_cpu_clocks_test.cpp ${PROJECT_SOURCE_DIR}/tools/cli/thread_cpu_clocks.cpp)
# bench --json's floor (fma_peak_gflops, flops_per_call, floor_us, floor_ratio) beside every older key.
add_test(NAME cli.bench_floor
         COMMAND ${TRAJRT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/bench_floor.py $<TARGET_FILE:trajrt>
                 ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt)
set_tests_properties(cli.bench_floor PROPERTIES FIXTURES_REQUIRED convert_models)

# ---------------------------------------------------------------- embedding
# The C API against the C++ API; the JSON scene reader.
trajrt_runtime_gtest(c_api_test runtime/c_api_test.cpp)
trajrt_runtime_gtest(c_api_promises_test runtime/c_api_promises_test.cpp)
trajrt_runtime_gtest(json_scene_reader_test data/json_scene_reader_test.cpp)
target_compile_definitions(json_scene_reader_test PRIVATE TRAJRT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# trajrt predict on a JSON scene (the ETH test scene around t = 137, rebased to t = 7).
add_test(NAME cli.predict_json_scene
         COMMAND trajrt predict --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                 --data ${CMAKE_CURRENT_SOURCE_DIR}/data/eth_t137_scene.json --t 7 --json)
set_tests_properties(cli.predict_json_scene PROPERTIES FIXTURES_REQUIRED convert_models
                     PASS_REGULAR_EXPRESSION "^\\{\"agents\":\\[\\{\"id\":\"41\"")
# A scene at another dt than the model's: one warning line on stderr, still predicted (exit 0).
add_test(NAME cli.predict_dt_mismatch_warns
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/mismatch_warning.sh $<TARGET_FILE:trajrt>
                 ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt ${CMAKE_CURRENT_SOURCE_DIR}/data/eth_t137_scene.json)
set_tests_properties(cli.predict_dt_mismatch_warns PROPERTIES FIXTURES_REQUIRED convert_models)
trajrt_cli_exit2_test(predict_json_malformed predict --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                      --data ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.json --t 7)
trajrt_cli_exit2_test(predict_json_derivative predict --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                      --data ${CMAKE_CURRENT_SOURCE_DIR}/data/eth_t137_scene.json --t 7 --derivative causal)

# Every command's --help exits 0 and mentions each of its flags; an unknown flag
# is an error on stderr (tests/cli/check_help.sh). check-golden, eval, plot and
# bench do not list --help yet, and plot not its --output alias of -o: add them here when
# their help does.
function(trajrt_cli_help_test command)
  add_test(NAME cli.help_flags_${command}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_help.sh $<TARGET_FILE:trajrt> ${command} ${ARGN})
endfunction()
add_test(NAME cli.help_flags_main
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_help.sh $<TARGET_FILE:trajrt> -
                 inspect check-golden predict eval plot bench --help --version)
trajrt_cli_help_test(inspect --precision --json --help)
trajrt_cli_help_test(predict --model --data --t --derivative --online --top --prune-mass --prune-topk --deadline-us --precision
                     --json --help)
trajrt_cli_help_test(check-golden --model --golden --kernels --precision --json --help)
trajrt_cli_help_test(eval --model --data --derivative --metrics --seed --csv --prune-mass --prune-topk --precision --json
                     --help)
trajrt_cli_help_test(plot --model --data --t -o --output --derivative --help)
trajrt_cli_help_test(bench --model --agents --output --samples --threads --iterations --data --t --kernels
                     --prune-mass --prune-topk --deadline-us --precision --json --spin-us --tile-rows --help)
# Every command's --help text and usage errors (unknown flag, missing value, bad
# number), byte for byte with the exit status, as pinned in tests/cli/usage/<command>.txt
# (tests/cli/check_usage.sh; its --update writes those files).
foreach(command main inspect check-golden predict eval plot bench)
  add_test(NAME cli.usage_${command}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_usage.sh $<TARGET_FILE:trajrt>
                   ${CMAKE_CURRENT_SOURCE_DIR}/cli/usage/${command}.txt)
endforeach()
add_test(NAME cli.version COMMAND trajrt --version)
set_tests_properties(cli.version PROPERTIES PASS_REGULAR_EXPRESSION "^trajrt ${PROJECT_VERSION}\n$")
trajrt_runtime_gtest(nuscenes_golden_test runtime/nuscenes_golden_test.cpp)
trajrt_runtime_gtest(mode_pruning_test runtime/mode_pruning_test.cpp)
# PredictRequest::deadline_us: its tick clock and kDeadlineClaimRows are runtime internals.
trajrt_runtime_gtest(deadline_test runtime/deadline_test.cpp)
target_include_directories(deadline_test PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
# N > 1 latents: the joint-mode numbering and a two-latent model end to end.
trajrt_runtime_gtest(latent_modes_test runtime/latent_modes_test.cpp)
target_include_directories(latent_modes_test PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
trajrt_runtime_gtest(graph_rewrites_test runtime/graph_rewrites_test.cpp)
trajrt_runtime_gtest(stack_birnn_test runtime/stack_birnn_test.cpp)
# These tests drive GraphExecutor, an internal of the runtime.
target_include_directories(graph_rewrites_test PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
target_include_directories(stack_birnn_test PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
# The decoder's step-0 tables against the plain products (runtime internals).
trajrt_runtime_gtest(decoder_step0_test runtime/decoder_step0_test.cpp)
target_include_directories(decoder_step0_test PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
trajrt_runtime_gtest(map_patch_test runtime/map_patch_test.cpp)
target_include_directories(map_patch_test PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
trajrt_runtime_gtest(encoder_workers_test runtime/encoder_workers_test.cpp)
target_include_directories(encoder_workers_test PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
trajrt_gtest(worker_pool_test SOURCES runtime/worker_pool_test.cpp)
target_link_libraries(worker_pool_test PRIVATE trajrt_runtime)
target_include_directories(worker_pool_test PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)

# ---------------------------------------------------------------- online
# Streaming prediction: incremental mode against the original's online goldens, window
# mode equal to offline at every step, bad frames, zero allocations per step.
# The whole-scene window tests take 7-12 min each under ASan: unit_long (the sanitizer stage
# runs the window mode on the online goldens, OnlineGoldens.WindowEqualsOfflineAtEveryStep).
# The zero-allocation stream (12 runs of 250 steps, 13 min under ASan) is unit_long too:
# counting allocations is the Release build's job, and the same step and predict code runs
# under ASan in the online golden, bad-frame and two-thread tests.
trajrt_runtime_gtest(online_predictor_test runtime/online_predictor_test.cpp
                     LONG_TESTS "Models/OnlineWindow.WholeEthSceneEqualsOffline/*")
trajrt_runtime_gtest(online_no_allocation_test runtime/online_no_allocation_test.cpp
                     LONG_TESTS "OnlineNoAllocation.*")
# The incremental bi-rnn influence against the model's bi-rnn op run offline over the
# edge types in the original's Counter order (ped_birnn; two edge types on a synthetic model).
trajrt_runtime_gtest(online_birnn_test runtime/online_birnn_test.cpp)
target_include_directories(online_birnn_test PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
# check-golden on the four online golden files (format tpp-online-golden-1).
foreach(case eth_vel:eth_test_biwi_eth zara1_attention_radius_3:zara1_test_crowds_zara01
             int_ee:synA_intersection int_ee_me:synA_intersection)
  string(REPLACE ":" ";" parts ${case})
  list(GET parts 0 online_model)
  list(GET parts 1 online_file)
  add_test(NAME cli.check_golden_online_${online_model}
           COMMAND trajrt check-golden --model ${TRAJRT_TEST_MODELS_DIR}/${online_model}.trajrt
                   --golden ${TRAJRT_SHARED_DIR}/trajectron/goldens_online/${online_model}/${online_file}.json --json)
  set_tests_properties(cli.check_golden_online_${online_model} PROPERTIES FIXTURES_REQUIRED convert_models
                       PASS_REGULAR_EXPRESSION "\"ok\":true")
endforeach()
# trajrt predict --online: window mode prints what offline predict prints.
add_test(NAME cli.predict_online_window
         COMMAND sh -c "a=$(\"$0\" predict --model \"$1\" --data \"$2\" --t 137 --json) && b=$(\"$0\" predict --model \"$1\" --data \"$2\" --t 137 --json --online window) && test \"$a\" = \"$b\""
                 $<TARGET_FILE:trajrt> ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                 ${TRAJRT_SHARED_DIR}/trajectron/raw/eth/test/biwi_eth.txt)
set_tests_properties(cli.predict_online_window PROPERTIES FIXTURES_REQUIRED convert_models)
add_test(NAME cli.predict_online_incremental
         COMMAND trajrt predict --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                 --data ${TRAJRT_SHARED_DIR}/trajectron/raw/eth/test/biwi_eth.txt --t 137 --json --online incremental)
set_tests_properties(cli.predict_online_incremental PROPERTIES FIXTURES_REQUIRED convert_models
                     PASS_REGULAR_EXPRESSION "^\\{\"agents\":\\[\\{\"id\":\""
                     FAIL_REGULAR_EXPRESSION "\"traj\":null")  # every mode has a trajectory
# The bi-rnn influence runs incrementally too (tests/runtime/online_birnn_test.cpp checks its x).
add_test(NAME cli.predict_online_incremental_birnn
         COMMAND trajrt predict --model ${TRAJRT_TEST_MODELS_DIR}/ped_birnn.trajrt
                 --data ${TRAJRT_SHARED_DIR}/trajectron/raw/eth/test/biwi_eth.txt --t 137 --json --online incremental)
set_tests_properties(cli.predict_online_incremental_birnn PROPERTIES FIXTURES_REQUIRED convert_models
                     PASS_REGULAR_EXPRESSION "^\\{\"agents\":\\[\\{\"id\":\""
                     FAIL_REGULAR_EXPRESSION "\"traj\":null")
trajrt_cli_exit2_test(predict_online_bad_mode predict --model ${TRAJRT_TEST_MODELS_DIR}/eth_vel.trajrt
                      --data ${TRAJRT_SHARED_DIR}/trajectron/raw/eth/test/biwi_eth.txt --t 137 --online sometimes)

# ---------------------------------------------------------------- hardening
# Hostile scenes (each refused or defined, the predictor recovers to the goldens),
# determinism across predictors / processes / thread counts, and the threaded stress
# test that tools/test.sh also builds with ThreadSanitizer (build-tsan/).
trajrt_runtime_gtest(hostile_scenes_test hardening/hostile_scenes_test.cpp)
trajrt_runtime_gtest(determinism_test hardening/determinism_test.cpp)
trajrt_runtime_gtest(threads_stress_test hardening/threads_stress_test.cpp)
