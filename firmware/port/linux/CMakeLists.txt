# The firmware's Linux port: the portable core (firmware/core) as a node on CAN buses reached
# through the bus library's ports (SocketCAN or the virtual bus). `boogie fw` runs it as a
# process; `boogie walk` runs it as a thread.
find_package(ZLIB REQUIRED)
add_library(boogie_fw_linux STATIC src/linux_firmware.cpp src/control.cpp src/policy_blob.cpp)
target_include_directories(boogie_fw_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_fw_linux PUBLIC boogie_core boogie_bus PRIVATE boogie_warnings ZLIB::ZLIB)
