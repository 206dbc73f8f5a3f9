# Link guard for the portable core on the MCU toolchain: an image that runs both controllers,
# linked with every heap entry point wrapped and none of the wrappers defined. Any heap use in
# common/ or firmware/core (or in what they pull from newlib) fails as an undefined
# __wrap_* reference, so the build itself is the test.
# BOOGIE_HEAP_WRAP: the top-level CMakeLists.txt.

add_executable(core_link_guard link_guard_main.cpp)
target_link_libraries(core_link_guard PRIVATE boogie_core boogie_core_warnings)
target_compile_options(core_link_guard PRIVATE -fno-exceptions -fno-rtti)
target_link_options(core_link_guard PRIVATE
  -nostartfiles --specs=nano.specs
  ${BOOGIE_HEAP_WRAP}
  -Wl,--no-undefined -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/core_link_guard.map)

# The guard must be able to fail: a canary that calls malloc must not link with the same flags.
add_custom_target(heap_canary ALL
  COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER}
          "-DFLAGS=${CMAKE_CXX_FLAGS} -nostartfiles --specs=nano.specs ${BOOGIE_HEAP_WRAP}"
          -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/heap_canary.cpp -DOUT=${CMAKE_CURRENT_BINARY_DIR}/heap_canary.elf
          -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_link_failure.cmake
  COMMENT "Checking that the heap link guard rejects a malloc")

# Double is software-emulated on the M4F: no function outside set-up may call the soft-double
# library (checked on the linked image's disassembly).
add_custom_command(TARGET core_link_guard POST_BUILD
  COMMAND ${CMAKE_COMMAND} -DOBJDUMP=${CMAKE_OBJDUMP} -DIMAGE=$<TARGET_FILE:core_link_guard>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_soft_double.cmake
  COMMENT "Checking that the tick uses no double arithmetic")
