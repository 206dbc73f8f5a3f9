# The firmware's Linux port: the portable core's runner (firmware/core) as a node on CAN buses
# reached through the bus library's ports (SocketCAN, the virtual or the local bus), the control
# law the command line chooses, and the exported policy's loader and writer. `boogie fw` runs it
# as a process; `boogie walk` in its own thread or as a thread.
add_library(boogie_fw_linux STATIC src/linux_firmware.cpp src/control.cpp src/policy_blob.cpp)
target_include_directories(boogie_fw_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_fw_linux PUBLIC boogie_core boogie_bus PRIVATE boogie_warnings)
