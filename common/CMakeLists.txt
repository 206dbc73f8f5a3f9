# Robot description, fixed-point and math: header-only, portable (no heap, no OS, no I/O).
add_library(boogie_common INTERFACE)
add_library(boogie::common ALIAS boogie_common)
target_include_directories(boogie_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(boogie_common INTERFACE cxx_std_20)
