add_subdirectory(plant)
add_subdirectory(bus)
add_subdirectory(walk)
