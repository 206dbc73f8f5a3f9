# Host against MCU, built for the host and, in the cross builds, as images for the QEMU mps2
# boards; the tests run both and compare their hashes:
#  - the closed sequence (tick_sequence.hpp): a fixed feedback pattern through the runner, both
#    number types (a test image, mcu_tick_check);
#  - the replay of a recorded SIL run's frames through the firmware image itself
#    (firmware/port/mps2: boogie_firmware.elf) and through its loop on the host (host_replay);
#  - the watchdog: the image's test build that hangs (boogie_firmware_hang.elf) is reset.
if(BOOGIE_CORE_ONLY)
  boogie_mps2_image(mcu_tick_check mps2_test.ld mcu_tick_check.cpp)
  target_include_directories(mcu_tick_check PRIVATE ${PROJECT_SOURCE_DIR}/policies)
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
  set(cross ${PROJECT_SOURCE_DIR}/build/cross-${core})
  add_test(NAME Mcu.TickSequenceMatchesTheHost_${core}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_mcu.sh $<TARGET_FILE:host_tick_check> ${machine} ${cross}/tests/mcu/mcu_tick_check.elf)
  add_test(NAME Mcu.FirmwareImageReplaysTheSilRunAsTheHost_${core}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_replay.sh $<TARGET_FILE:boogie> $<TARGET_FILE:host_replay> ${machine}
                   ${cross}/firmware/port/mps2/boogie_firmware.elf)
  add_test(NAME Mcu.WatchdogResetsAHungLoop_${core}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_watchdog.sh ${machine} ${cross}/firmware/port/mps2/boogie_firmware_hang.elf)
  set_tests_properties(Mcu.TickSequenceMatchesTheHost_${core} Mcu.FirmwareImageReplaysTheSilRunAsTheHost_${core}
                       Mcu.WatchdogResetsAHungLoop_${core} PROPERTIES LABELS mcu TIMEOUT 300)
endforeach()
