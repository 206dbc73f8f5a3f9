# The reinforcement-learning environment over the walk (thesis chapters 4 and 6).
add_library(boogie_env STATIC src/env.cpp)
target_include_directories(boogie_env PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_env PUBLIC boogie_walk PRIVATE boogie_warnings)
