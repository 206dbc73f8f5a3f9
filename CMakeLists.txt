cmake_minimum_required(VERSION 3.25)
project(boogie VERSION 0.1.0 LANGUAGES CXX)

# BOOGIE_CORE_ONLY builds just the portable core (common/ + firmware/core), as the cross
# build for Cortex-M does; the desktop tools, the simulator and the tests need the host.
option(BOOGIE_CORE_ONLY "Build only the portable core (cross builds)" OFF)
# BOOGIE_FUZZ adds the libFuzzer targets of every decoder (tests/fuzz; clang only: the `fuzz` preset).
option(BOOGIE_FUZZ "Build the libFuzzer targets (tests/fuzz, clang)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Warnings are errors on the project's own code.
add_library(boogie_warnings INTERFACE)
target_compile_options(boogie_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow -Werror)
# The portable core also rejects silent float -> double promotion: double is software-emulated on
# the Cortex-M4F, so any double in the tick must be deliberate.
add_library(boogie_core_warnings INTERFACE)
target_link_libraries(boogie_core_warnings INTERFACE boogie_warnings)
target_compile_options(boogie_core_warnings INTERFACE -Wdouble-promotion)

# Floating-point results must not depend on the compiler's choice to fuse multiply-adds:
# the host and the MCU agree bit for bit only with contraction off (docs/ARCHITECTURE.md).
add_compile_options(-ffp-contract=off)

add_subdirectory(common)
add_subdirectory(firmware)

if(BOOGIE_CORE_ONLY)
  # Every MCU image links with the heap entry points wrapped and none of the wrappers defined:
  # a heap reference anywhere is an undefined symbol.
  set(BOOGIE_HEAP_WRAP
    "-Wl,--wrap=malloc,--wrap=free,--wrap=calloc,--wrap=realloc,--wrap=_malloc_r,--wrap=_free_r,--wrap=_sbrk,--wrap=_sbrk_r")
  add_subdirectory(tests/cross)
  add_subdirectory(firmware/port/mps2)
  add_subdirectory(tests/mcu)
  return()
endif()

enable_testing()
add_subdirectory(bus)
add_subdirectory(firmware/port/linux)
add_subdirectory(sim)
add_subdirectory(telemetry)
add_subdirectory(web/viewer)
add_subdirectory(tools)
add_subdirectory(tests)
