# Host against MCU: the same closed sequence (tick_sequence.hpp) built for the host and, in the
# cross builds, as an image for the QEMU mps2 boards; the test runs both and compares their hashes.
if(BOOGIE_CORE_ONLY)
  boogie_mps2_image(mcu_tick_check mcu_tick_check.cpp)
  target_include_directories(mcu_tick_check PRIVATE ${PROJECT_SOURCE_DIR}/policies)
  return()
endif()

add_executable(host_tick_check host_tick_check.cpp)
target_link_libraries(host_tick_check PRIVATE boogie_core boogie_warnings)
target_include_directories(host_tick_check PRIVATE ${PROJECT_SOURCE_DIR}/policies)

find_program(QEMU_SYSTEM_ARM qemu-system-arm)
foreach(board m4:mps2-an386 m7:mps2-an500)
  string(REPLACE ":" ";" parts ${board})
  list(GET parts 0 core)
  list(GET parts 1 machine)
  add_test(NAME Mcu.TickSequenceMatchesTheHost_${core}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_mcu.sh $<TARGET_FILE:host_tick_check> ${machine}
                   ${PROJECT_SOURCE_DIR}/build/cross-${core}/tests/mcu/mcu_tick_check.elf)
  set_tests_properties(Mcu.TickSequenceMatchesTheHost_${core} PROPERTIES LABELS mcu TIMEOUT 300)
endforeach()
