find_package(CLI11 REQUIRED)

add_executable(boogie
  main.cpp
  busload_command.cpp
  cpg_command.cpp
  cpg_trace.cpp
  export_command.cpp
  fw_command.cpp
  gnuplot.cpp
  log_command.cpp
  options.cpp
  policy_run.cpp
  train_command.cpp
  walk_command.cpp
  walk_output.cpp
  walk_telemetry.cpp)
target_link_libraries(boogie PRIVATE boogie_core boogie_bus boogie_walk boogie_train boogie_analysis boogie_io boogie_telemetry CLI11::CLI11 boogie_warnings)
# The policy `boogie walk` uses by default (trained, recorded and shipped in policies/).
target_compile_definitions(boogie PRIVATE BOOGIE_DEFAULT_POLICY="${PROJECT_SOURCE_DIR}/policies/default.bqn")
