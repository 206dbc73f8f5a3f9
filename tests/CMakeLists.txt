find_package(GTest REQUIRED)

add_library(boogie_test_support INTERFACE)
target_include_directories(boogie_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(boogie_test_support INTERFACE boogie_core boogie_analysis GTest::gtest GTest::gtest_main)

include(GoogleTest)

# One binary per folder of the tree it tests.
function(boogie_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE boogie_test_support boogie_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

boogie_unit_test(common_test
  unit/common/fixed_test.cpp
  unit/common/math_test.cpp
  unit/common/robot_test.cpp
  unit/common/can_protocol_test.cpp
  unit/common/can_dbc_test.cpp)
target_compile_definitions(common_test PRIVATE BOOGIE_DBC_PATH="${PROJECT_SOURCE_DIR}/common/can/boogie.dbc")

boogie_unit_test(core_test
  unit/core/hopf_test.cpp
  unit/core/body_layer_test.cpp
  unit/core/limb_layer_test.cpp
  unit/core/gait_switch_test.cpp
  unit/core/pd_test.cpp
  unit/core/controller_test.cpp
  unit/core/reflex_test.cpp
  unit/core/firmware_node_test.cpp
  unit/core/motion_test.cpp
  unit/core/firmware_runner_test.cpp)

boogie_unit_test(plant_test unit/plant/plant_test.cpp unit/plant/sensors_test.cpp unit/plant/terrain_test.cpp unit/plant/servo_test.cpp)
target_link_libraries(plant_test PRIVATE boogie_plant)

boogie_unit_test(bus_test unit/bus/busload_test.cpp unit/bus/virtual_bus_test.cpp unit/bus/lock_step_gate_test.cpp)
target_link_libraries(bus_test PRIVATE boogie_bus boogie_core)

boogie_unit_test(nodes_test unit/nodes/plant_nodes_test.cpp)
target_link_libraries(nodes_test PRIVATE boogie_nodes)

# The real-time walk runs alone (RUN_SERIAL): it bounds the share of ticks that miss their
# deadline, measured with no other test beside it (unit/walk/walk_test.cpp).
add_executable(walk_test unit/walk/walk_test.cpp)
target_link_libraries(walk_test PRIVATE boogie_test_support boogie_warnings boogie_walk)
gtest_discover_tests(walk_test DISCOVERY_TIMEOUT 60 TEST_FILTER "-Walk.RealTimeModeKeepsTheWallClockAndTheWiresTimes" PROPERTIES TIMEOUT 600)
add_test(NAME Walk.RealTimeModeKeepsTheWallClockAndTheWiresTimes
         COMMAND walk_test --gtest_filter=Walk.RealTimeModeKeepsTheWallClockAndTheWiresTimes)
set_tests_properties(Walk.RealTimeModeKeepsTheWallClockAndTheWiresTimes PROPERTIES RUN_SERIAL TRUE TIMEOUT 120)
target_compile_definitions(walk_test PRIVATE BOOGIE_DEFAULT_POLICY="${PROJECT_SOURCE_DIR}/policies/default.bqn")

# The two physics engines walk the same robot alike (issue 23).
boogie_unit_test(engines_agreement_test unit/walk/engines_agreement_test.cpp)
target_link_libraries(engines_agreement_test PRIVATE boogie_walk)

# The fault-injection campaign on the lock-step virtual bus (issue 8).
boogie_unit_test(fault_test unit/walk/fault_test.cpp)
target_link_libraries(fault_test PRIVATE boogie_walk)

# A host commanding the walk over the bus (issue 21).
boogie_unit_test(command_test unit/walk/command_test.cpp)
target_link_libraries(command_test PRIVATE boogie_walk)
target_compile_definitions(command_test PRIVATE BOOGIE_DEFAULT_POLICY="${PROJECT_SOURCE_DIR}/policies/default.bqn")

boogie_unit_test(env_test unit/env/env_test.cpp)
target_link_libraries(env_test PRIVATE boogie_env)

boogie_unit_test(train_test unit/train/train_test.cpp)
target_link_libraries(train_test PRIVATE boogie_train)
# The training's worker threads (also under TSan: the debug-tsan preset).
boogie_unit_test(workers_test unit/train/workers_test.cpp)
target_link_libraries(workers_test PRIVATE boogie_train)
boogie_unit_test(export_test unit/train/export_test.cpp)
find_package(ZLIB REQUIRED)
target_link_libraries(export_test PRIVATE boogie_train ZLIB::ZLIB)
target_compile_definitions(export_test PRIVATE BOOGIE_DEFAULT_POLICY="${PROJECT_SOURCE_DIR}/policies/default.bqn")

# The plant's two engines hold the same robot.
boogie_unit_test(plant_engines_test unit/plant/engines_test.cpp)
target_link_libraries(plant_engines_test PRIVATE boogie_core boogie_plant)
boogie_unit_test(replay_test unit/tools/replay_test.cpp)
target_link_libraries(replay_test PRIVATE boogie_replay)
# `boogie view`'s server from several clients (also under TSan: the debug-tsan preset).
boogie_unit_test(view_server_test unit/tools/view_server_test.cpp)
target_link_libraries(view_server_test PRIVATE boogie_replay PkgConfig::HTTPLIB)

# Counts heap use by replacing operator new and malloc in its own binary. Sanitizers replace the
# allocator themselves, so this test runs in the unsanitized builds only.
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  add_executable(core_no_alloc_test unit/core/no_alloc_test.cpp)
  target_link_libraries(core_no_alloc_test PRIVATE boogie_test_support boogie_warnings)
  gtest_discover_tests(core_no_alloc_test)
endif()

# The repository's own rules: README's test command is what CI runs.
add_test(NAME repo.ci_runs_the_readme_test_command
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/repo/check_ci_command.cmake)

add_subdirectory(cli)
add_subdirectory(browser)
add_subdirectory(bench)
add_subdirectory(mcu)
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  add_subdirectory(hil)
endif()
if(BOOGIE_FUZZ)
  add_subdirectory(fuzz)
endif()
