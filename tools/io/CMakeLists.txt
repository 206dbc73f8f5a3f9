# Desktop file output (atomic writes).
add_library(boogie_io STATIC src/atomic_file.cpp)
target_include_directories(boogie_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_io PRIVATE boogie_warnings)
