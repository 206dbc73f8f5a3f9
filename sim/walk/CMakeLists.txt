# Lock-stepped walking: firmware core + ODE plant in one process (desktop).
add_library(boogie_walk STATIC src/walk.cpp src/links.cpp)
target_include_directories(boogie_walk PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_walk PUBLIC boogie_core boogie_plant boogie_bus boogie_nodes PRIVATE boogie_warnings)
