# libFuzzer targets for every decoder (BOOGIE_FUZZ, the `fuzz` preset: clang, ASan + UBSan).
# The libraries are built with -fsanitize=fuzzer-no-link (coverage, from the preset's flags);
# only these executables link libFuzzer's main. tools/scripts/fuzz.sh runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BOOGIE_FUZZ needs clang (libFuzzer): configure with the fuzz preset")
endif()

find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)

# The readers of `boogie log`, `boogie plot` and `boogie view` live in the boogie executable's
# sources; compiled here once for the fuzz targets.
add_library(boogie_fuzz_cli_readers STATIC
  ${PROJECT_SOURCE_DIR}/tools/boogie/log_command.cpp
  ${PROJECT_SOURCE_DIR}/tools/boogie/plot_command.cpp
  ${PROJECT_SOURCE_DIR}/tools/boogie/gnuplot.cpp
  ${PROJECT_SOURCE_DIR}/tools/boogie/options.cpp)
target_include_directories(boogie_fuzz_cli_readers PUBLIC ${PROJECT_SOURCE_DIR}/tools/boogie)
target_link_libraries(boogie_fuzz_cli_readers PUBLIC boogie_replay boogie_telemetry boogie_io boogie_walk boogie_core boogie_bus
                      CLI11::CLI11 PRIVATE boogie_warnings)

add_custom_target(boogie_fuzz)

function(boogie_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} ZLIB::ZLIB boogie_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(boogie_fuzz ${name})
endfunction()

boogie_fuzz_target(fuzz_can_frame boogie_core boogie_bus boogie_nodes)
boogie_fuzz_target(fuzz_can_dbc boogie_common)
target_include_directories(fuzz_can_dbc PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(fuzz_can_dbc PRIVATE BOOGIE_DBC_PATH="${PROJECT_SOURCE_DIR}/common/can/boogie.dbc")
boogie_fuzz_target(fuzz_topology boogie_bus)
boogie_fuzz_target(fuzz_policy_blob boogie_fw_linux)
boogie_fuzz_target(fuzz_policy_file boogie_train)
boogie_fuzz_target(fuzz_checkpoint boogie_train)
boogie_fuzz_target(fuzz_candump boogie_fuzz_cli_readers)
boogie_fuzz_target(fuzz_lcm_log boogie_fuzz_cli_readers)
