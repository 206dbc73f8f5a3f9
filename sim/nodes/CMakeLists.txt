# The robot's bus nodes around the plant: servo boards, foot sensors, IMU, time master.
add_library(boogie_nodes STATIC src/plant_nodes.cpp)
target_include_directories(boogie_nodes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_nodes PUBLIC boogie_bus boogie_plant PRIVATE boogie_warnings)
