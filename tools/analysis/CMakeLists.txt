# Measuring CPG output (extremes, lags, duty factors): desktop only.
add_library(boogie_analysis STATIC src/oscillator_events.cpp)
target_include_directories(boogie_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_analysis PRIVATE boogie_warnings)
