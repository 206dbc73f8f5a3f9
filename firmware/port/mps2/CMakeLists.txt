# The QEMU mps2 port (AN386 Cortex-M4F, AN500 Cortex-M7): start-up, vector table, linker scripts,
# semihosting, the board's timer, SysTick and watchdog, and the firmware image (src/main.cpp).
# boogie_mps2_image(NAME LINKER_SCRIPT SOURCES...) links an image with the heap guard.
add_library(boogie_mps2 OBJECT src/startup.cpp)
target_include_directories(boogie_mps2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(boogie_mps2 PRIVATE -fno-exceptions -fno-rtti)

set(BOOGIE_MPS2_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "")
function(boogie_mps2_image name script)
  add_executable(${name} ${ARGN} $<TARGET_OBJECTS:boogie_mps2>)
  target_include_directories(${name} PRIVATE ${BOOGIE_MPS2_DIR}/include)
  target_link_libraries(${name} PRIVATE boogie_core boogie_core_warnings)
  target_compile_options(${name} PRIVATE -fno-exceptions -fno-rtti -fstack-usage)
  target_link_options(${name} PRIVATE -nostartfiles --specs=nano.specs -L${BOOGIE_MPS2_DIR} -T${BOOGIE_MPS2_DIR}/${script} ${BOOGIE_HEAP_WRAP}
                      -Wl,--no-undefined -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${name}.map)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS "${BOOGIE_MPS2_DIR}/${script};${BOOGIE_MPS2_DIR}/mps2_sections.ld")
endfunction()

# The firmware image, and a test build of it whose loop hangs at tick 100 (for the watchdog).
# The board's PSRAM, where QEMU loads the stimulus: AN386 0x21000000, AN500 0x60000000.
if(BOOGIE_MCU_FLAGS MATCHES "cortex-m7")
  set(stimulus_addr 0x60000000U)
else()
  set(stimulus_addr 0x21000000U)
endif()
foreach(image boogie_firmware boogie_firmware_hang)
  boogie_mps2_image(${image} mps2_app.ld src/main.cpp)
  target_include_directories(${image} PRIVATE ${PROJECT_SOURCE_DIR}/policies)
  target_compile_definitions(${image} PRIVATE BOOGIE_STIMULUS_ADDR=${stimulus_addr})
endforeach()
target_compile_definitions(boogie_firmware_hang PRIVATE BOOGIE_HANG_AT_TICK=100)
# On the M4F, which emulates double in software, the loop may not call the soft-double library.
if(NOT BOOGIE_MCU_FLAGS MATCHES "cortex-m7")
  add_custom_command(TARGET boogie_firmware POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DOBJDUMP=${CMAKE_OBJDUMP} -DIMAGE=$<TARGET_FILE:boogie_firmware>
            -P ${PROJECT_SOURCE_DIR}/tests/cross/check_soft_double.cmake
    COMMENT "Checking that the firmware loop uses no double arithmetic")
endif()
