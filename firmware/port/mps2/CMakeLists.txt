# The QEMU mps2 port (AN386 Cortex-M4F, AN500 Cortex-M7): start-up, vector table, linker script
# and semihosting. boogie_mps2_image(NAME SOURCES...) links an image with the heap guard.
add_library(boogie_mps2 OBJECT src/startup.cpp)
target_include_directories(boogie_mps2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(boogie_mps2 PRIVATE -fno-exceptions -fno-rtti)

set(BOOGIE_MPS2_LD ${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld CACHE INTERNAL "")
function(boogie_mps2_image name)
  add_executable(${name} ${ARGN} $<TARGET_OBJECTS:boogie_mps2>)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/include)
  target_link_libraries(${name} PRIVATE boogie_core boogie_core_warnings)
  target_compile_options(${name} PRIVATE -fno-exceptions -fno-rtti -fstack-usage)
  target_link_options(${name} PRIVATE -nostartfiles --specs=nano.specs -T${BOOGIE_MPS2_LD} ${BOOGIE_HEAP_WRAP}
                      -Wl,--no-undefined -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${name}.map)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${BOOGIE_MPS2_LD})
endfunction()
