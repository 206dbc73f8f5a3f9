# CAN buses on the desktop: topology and worst-case load; the port interface and its backends
# (kernel SocketCAN, the userspace virtual bus).
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
add_library(boogie_bus STATIC src/topology.cpp src/port.cpp src/socketcan.cpp src/virtual_bus.cpp src/faults.cpp src/fault_injector.cpp src/proxy.cpp src/candump_log.cpp src/local_bus.cpp src/lock_step_gate.cpp)
target_include_directories(boogie_bus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_bus PUBLIC boogie_common Threads::Threads PRIVATE nlohmann_json::nlohmann_json boogie_warnings)
