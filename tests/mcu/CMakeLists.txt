# Host against MCU, built for the host and, in the cross builds, as images for the QEMU mps2
# boards; the tests run both and compare their hashes:
#  - the closed sequence (tick_sequence.hpp): a fixed feedback pattern, both number types;
#  - the replay (replay.hpp) of a recorded SIL run's frames through the CAN driver.
if(BOOGIE_CORE_ONLY)
  # The board's PSRAM, where QEMU loads the replay's stimulus: AN386 0x21000000, AN500 0x60000000.
  if(BOOGIE_MCU_FLAGS MATCHES "cortex-m7")
    set(stimulus_addr 0x60000000U)
  else()
    set(stimulus_addr 0x21000000U)
  endif()
  foreach(image mcu_tick_check mcu_replay)
    boogie_mps2_image(${image} ${image}.cpp)
    target_include_directories(${image} PRIVATE ${PROJECT_SOURCE_DIR}/policies)
  endforeach()
  target_compile_definitions(mcu_replay PRIVATE BOOGIE_STIMULUS_ADDR=${stimulus_addr})
  # The replay is the firmware's loop as it runs (node, policy, controller): on the M4F, which
  # emulates double in software, none of it may call the soft-double library.
  if(NOT BOOGIE_MCU_FLAGS MATCHES "cortex-m7")
    add_custom_command(TARGET mcu_replay POST_BUILD
      COMMAND ${CMAKE_COMMAND} -DOBJDUMP=${CMAKE_OBJDUMP} -DIMAGE=$<TARGET_FILE:mcu_replay>
              -P ${PROJECT_SOURCE_DIR}/tests/cross/check_soft_double.cmake
      COMMENT "Checking that the firmware loop uses no double arithmetic")
  endif()
  return()
endif()

foreach(host host_tick_check host_replay)
  add_executable(${host} ${host}.cpp)
  target_link_libraries(${host} PRIVATE boogie_core boogie_warnings)
  target_include_directories(${host} PRIVATE ${PROJECT_SOURCE_DIR}/policies ${PROJECT_SOURCE_DIR}/firmware/port/mps2/include)
endforeach()

foreach(board m4:mps2-an386 m7:mps2-an500)
  string(REPLACE ":" ";" parts ${board})
  list(GET parts 0 core)
  list(GET parts 1 machine)
  add_test(NAME Mcu.TickSequenceMatchesTheHost_${core}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_mcu.sh $<TARGET_FILE:host_tick_check> ${machine}
                   ${PROJECT_SOURCE_DIR}/build/cross-${core}/tests/mcu/mcu_tick_check.elf)
  add_test(NAME Mcu.RecordedSilRunMatchesTheHost_${core}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_replay.sh $<TARGET_FILE:boogie> $<TARGET_FILE:host_replay> ${machine}
                   ${PROJECT_SOURCE_DIR}/build/cross-${core}/tests/mcu/mcu_replay.elf)
  set_tests_properties(Mcu.TickSequenceMatchesTheHost_${core} Mcu.RecordedSilRunMatchesTheHost_${core} PROPERTIES LABELS mcu TIMEOUT 300)
endforeach()
