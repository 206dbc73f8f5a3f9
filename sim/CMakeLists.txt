add_subdirectory(plant)
add_subdirectory(bus)
add_subdirectory(nodes)
add_subdirectory(walk)
