# The ODE plant (desktop).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(Eigen3 REQUIRED NO_MODULE)

# The ground alone (no ODE): what the plant stands on and `boogie view` draws.
add_library(boogie_terrain STATIC src/terrain.cpp)
target_include_directories(boogie_terrain PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_terrain PUBLIC boogie_common PRIVATE boogie_warnings)

add_library(boogie_plant STATIC src/plant.cpp src/sensors.cpp)
target_include_directories(boogie_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_plant PUBLIC boogie_common boogie_terrain Eigen3::Eigen PRIVATE PkgConfig::ODE boogie_warnings)
