find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# A run's telemetry as the 3D replay and its web server (`boogie view`), apart so that their unit
# tests link them.
add_library(boogie_replay STATIC replay.cpp view_server.cpp)
target_include_directories(boogie_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(boogie_replay PUBLIC boogie_common boogie_terrain boogie_telemetry nlohmann_json::nlohmann_json Threads::Threads
                      PRIVATE PkgConfig::HTTPLIB boogie_warnings)

add_executable(boogie
  main.cpp
  busload_command.cpp
  cpg_command.cpp
  cpg_trace.cpp
  eval_command.cpp
  export_command.cpp
  fw_command.cpp
  host_command.cpp
  gnuplot.cpp
  log_command.cpp
  options.cpp
  plot_command.cpp
  policy_run.cpp
  stop_signal.cpp
  train_command.cpp
  walk_command.cpp
  walk_output.cpp
  walk_telemetry.cpp
  view_command.cpp)
# Every subcommand's file includes CLI11 2.1, whose header alone costs 13 s of code generation
# per file under ASan (it defines its validators in every file): the subcommands compile as two
# unity files (measured: docs/ARCHITECTURE.md, "Build time").
set_target_properties(boogie PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 9)
target_link_libraries(boogie PRIVATE boogie_core boogie_bus boogie_walk boogie_train boogie_train_mpi boogie_analysis boogie_io boogie_telemetry CLI11::CLI11 boogie_warnings)
# The policy `boogie walk` uses by default (trained, recorded and shipped in policies/).
target_compile_definitions(boogie PRIVATE BOOGIE_DEFAULT_POLICY="${PROJECT_SOURCE_DIR}/policies/default.bqn")
# `boogie view` serves the page web/viewer bundles into the build tree.
target_link_libraries(boogie PRIVATE boogie_replay)
target_compile_definitions(boogie PRIVATE BOOGIE_VIEWER_DIR="${BOOGIE_VIEWER_DIR}")
add_dependencies(boogie boogie_viewer)
