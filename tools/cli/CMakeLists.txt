# The `trajrt` command-line tool: one <name>_command.cpp per subcommand.
add_executable(trajrt
  main.cpp
  arg_parser.cpp
  inspect_command.cpp
  check_golden_command.cpp
  predict_command.cpp
  online_predict.cpp
  eval_command.cpp
  plot_command.cpp
  bench_command.cpp
  precision_flag.cpp
  fma_peak.cpp
  thread_cpu_clocks.cpp)
target_link_libraries(trajrt PRIVATE trajrt_graph trajrt_golden trajrt_data trajrt_eval nlohmann_json::nlohmann_json CLI11::CLI11)
trajrt_enable_warnings(trajrt)
