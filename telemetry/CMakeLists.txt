# Telemetry over LCM (desktop only: the MCU core never sees it). The message types are the .lcm
# files in lcm/; lcm-gen turns them into C++ headers in the build tree (boogie_lcm/*.hpp).
find_program(BOOGIE_LCM_GEN lcm-gen REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)

set(types trunk_state_t joint_states_t commands_t cpg_state_t policy_action_t reward_terms_t bus_stats_t host_command_t world_t)
set(generated_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(headers "")
foreach(type IN LISTS types)
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/lcm/${type}.lcm)
  set(header ${generated_dir}/boogie_lcm/${type}.hpp)
  add_custom_command(OUTPUT ${header}
    COMMAND ${BOOGIE_LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath ${generated_dir} ${source}
    DEPENDS ${source}
    COMMENT "lcm-gen ${type}.lcm")
  list(APPEND headers ${header})
endforeach()
add_custom_target(boogie_lcm_types DEPENDS ${headers})

add_library(boogie_telemetry src/lcm_log.cpp src/lcm_log_reader.cpp)
add_dependencies(boogie_telemetry boogie_lcm_types)
target_include_directories(boogie_telemetry PUBLIC include)
# lcm-gen's code is not ours: its headers are system headers to our warnings.
target_include_directories(boogie_telemetry SYSTEM PUBLIC ${generated_dir})
target_link_libraries(boogie_telemetry PUBLIC PkgConfig::LCM PRIVATE boogie_warnings)
# LCM 1.3's coretypes decode a double by storing through an int64_t pointer to it: under strict
# aliasing GCC -O2 may read the double before the store (seen: every scalar double of a decoded
# message read 0). Whoever includes the generated headers compiles without that assumption.
target_compile_options(boogie_telemetry INTERFACE -fno-strict-aliasing)
