# The ODE plant (desktop).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(Eigen3 REQUIRED NO_MODULE)

add_library(boogie_plant STATIC src/plant.cpp src/sensors.cpp src/terrain.cpp)
target_include_directories(boogie_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_plant PUBLIC boogie_common Eigen3::Eigen PRIVATE PkgConfig::ODE boogie_warnings)
