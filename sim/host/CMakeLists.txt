# The host: what it commands (a held command, a script, a mission and its path follower) and the
# node that puts it on the bus. Used by the walk's host and by `boogie host`.
add_library(boogie_host STATIC src/command.cpp src/host_node.cpp)
target_include_directories(boogie_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_host PUBLIC boogie_core PRIVATE boogie_warnings)
