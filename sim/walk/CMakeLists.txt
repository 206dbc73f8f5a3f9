# Walking in simulation: the ODE plant with the firmware over CAN buses (desktop).
#   walk.cpp        the walk: ticks, metrics, isdone, the summary
#   bus_link.cpp    how the plant's nodes and the firmware talk (links.hpp): buses, the tick's
#                   frames both ways, settling and the bus report
#   bus_logger.hpp  candump logs of buses that do not log themselves (SocketCAN)
#   node_thread.hpp a node in its own thread (the firmware, the proxy)
#   command_latency.hpp  real time: each tick's command latency
add_library(boogie_walk STATIC src/walk.cpp src/bus_link.cpp)
target_include_directories(boogie_walk PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_walk PUBLIC boogie_core boogie_fw_linux boogie_plant boogie_bus boogie_nodes boogie_host PRIVATE boogie_warnings)
