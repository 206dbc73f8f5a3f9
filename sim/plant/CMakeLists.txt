# The plant (desktop): ODE, the reference, and MuJoCo, the second engine.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(Eigen3 REQUIRED NO_MODULE)

# The ground alone (no ODE): what the plant stands on and `boogie view` draws.
add_library(boogie_terrain STATIC src/terrain.cpp)
target_include_directories(boogie_terrain PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_terrain PUBLIC boogie_common PRIVATE boogie_warnings)

# Debian's MuJoCo 2.2, found by hand: its mujocoConfig.cmake names /usr/include/libqhull_r/,
# which libmujoco-dev does not bring.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY mujoco REQUIRED)

add_library(boogie_plant STATIC src/plant.cpp src/ode_engine.cpp src/mujoco_engine.cpp src/sensors.cpp)
target_include_directories(boogie_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${MUJOCO_INCLUDE_DIR})
target_link_libraries(boogie_plant PUBLIC boogie_common boogie_terrain Eigen3::Eigen PRIVATE PkgConfig::ODE ${MUJOCO_LIBRARY} boogie_warnings)
