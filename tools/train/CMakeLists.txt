# Offline training of the policy: the networks, DDPG and TD3, the trainer and the policy file.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
add_library(boogie_train STATIC src/mlp.cpp src/agent.cpp src/binary_io.cpp src/episode.cpp src/policy.cpp src/rollouts.cpp src/trainer.cpp src/export.cpp)
target_include_directories(boogie_train PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(boogie_train PUBLIC boogie_env boogie_fw_linux Eigen3::Eigen PRIVATE boogie_io ZLIB::ZLIB Threads::Threads boogie_warnings)

# Rollout workers as MPI ranks (`mpirun --enable-recovery -np N boogie train`): Open MPI from Debian.
# MPI's C API from C++ (its C++ bindings are deprecated and not wanted).
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI REQUIRED COMPONENTS CXX)
add_library(boogie_train_mpi STATIC src/mpi_rollouts.cpp)
target_link_libraries(boogie_train_mpi PUBLIC boogie_train PRIVATE MPI::MPI_CXX boogie_warnings)
