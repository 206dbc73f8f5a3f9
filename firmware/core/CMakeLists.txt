# The firmware's control core: CPG, joint mapping, PD, the tick. Portable C++20: no heap, no
# exceptions, no RTTI, no OS headers, no I/O.
add_library(boogie_core STATIC
  src/cpg.cpp
  src/controller.cpp)
add_library(boogie::core ALIAS boogie_core)
target_include_directories(boogie_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_core PUBLIC boogie_common PRIVATE boogie_core_warnings)
target_compile_options(boogie_core PRIVATE -fno-exceptions -fno-rtti)
