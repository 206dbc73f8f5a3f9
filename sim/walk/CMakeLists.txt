# Walking in simulation: the ODE plant with the firmware, by direct call or over CAN (desktop).
add_library(boogie_walk STATIC src/walk.cpp src/links.cpp)
target_include_directories(boogie_walk PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_walk PUBLIC boogie_core boogie_fw_linux boogie_plant boogie_bus boogie_nodes PRIVATE boogie_warnings)
