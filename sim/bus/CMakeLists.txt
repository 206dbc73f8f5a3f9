# CAN buses on the desktop: topology and worst-case load; backends (SocketCAN, virtual bus).
find_package(nlohmann_json 3 REQUIRED)
add_library(boogie_bus STATIC src/topology.cpp)
target_include_directories(boogie_bus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_bus PUBLIC boogie_common PRIVATE nlohmann_json::nlohmann_json boogie_warnings)
