add_subdirectory(plant)
add_subdirectory(nodes)
add_subdirectory(walk)
add_subdirectory(env)
