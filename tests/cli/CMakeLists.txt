# The `boogie` executable, run as a user would: exit codes, messages, files on disk.
add_executable(cli_test cpg_cli_test.cpp walk_cli_test.cpp sim_fw_cli_test.cpp train_cli_test.cpp busload_cli_test.cpp atomic_file_test.cpp
  telemetry_cli_test.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(cli_test PRIVATE boogie_test_support boogie_io boogie_telemetry nlohmann_json::nlohmann_json boogie_warnings)
target_compile_definitions(cli_test PRIVATE BOOGIE_EXE="$<TARGET_FILE:boogie>" BOOGIE_DEFAULT_POLICY="${PROJECT_SOURCE_DIR}/policies/default.bqn"
  BOOGIE_SHIPPED_FLOAT_POLICY="${PROJECT_SOURCE_DIR}/policies/default.policy" BOOGIE_MUJOCO_POLICY="${PROJECT_SOURCE_DIR}/policies/trained-in-mujoco.policy" BOOGIE_SHIPPED_POLICY_HEADER="${PROJECT_SOURCE_DIR}/policies/default_policy.hpp"
  BOOGIE_LCM_COUNT="$<TARGET_FILE:lcm_count>" BOOGIE_CPG_CSV_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/cpg_csv_check.py")
add_dependencies(cli_test boogie lcm_count)

# A subscriber that counts LCM messages (the telemetry test runs it beside lcm-logplayer).
add_executable(lcm_count lcm_count.cpp)
target_link_libraries(lcm_count PRIVATE boogie_telemetry boogie_warnings)
# Under ASan, beside another test (ctest -j2), a training smoke run takes up to twice its 65 s alone.
# The two telemetry tests over UDP multicast run alone (RUN_SERIAL): a receiver starved of the CPU
# drops what its socket cannot buffer, and beside another ASan test one lost 156 of 2,022 messages
# (the clean-clone CI run of 2026-12-22 12:40).
set(multicast_tests Telemetry.TheWalksLcmLogReplaysEveryMessageToASubscriberInAPrivateNetwork
                    Telemetry.AWalkSendsItLiveToASubscriberInAPrivateNetwork)
# Issue 21's acceptance of the shipped policy, 20 commands over 20 seeds each (about 4 min in the
# release build), runs in the release build only, like the MPI and HIL tests: under ASan it would
# take some 15 min, and the same eval path runs there in ShippedPolicy.WalksARegularTripodOnUnseenSeeds.
set(release_only_tests ShippedPolicy.TracksEveryCommandOnUnseenSeeds)
list(JOIN multicast_tests ":" multicast_filter)
list(JOIN release_only_tests ":" release_only_filter)
gtest_discover_tests(cli_test TEST_FILTER "-${multicast_filter}:${release_only_filter}" PROPERTIES TIMEOUT 300)
foreach(t IN LISTS multicast_tests)
  add_test(NAME ${t} COMMAND cli_test --gtest_filter=${t})
  set_tests_properties(${t} PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
endforeach()
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  foreach(t IN LISTS release_only_tests)
    add_test(NAME ${t} COMMAND cli_test --gtest_filter=${t})
    set_tests_properties(${t} PROPERTIES TIMEOUT 900 LABELS acceptance COST 1000)
  endforeach()
endif()

# The candump logs read by an independent client: python-can from Debian (python3-can), run by
# Debian's own interpreter.
add_test(NAME CandumpLog.PythonCanReadsWhatTheSummaryCounts
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/candump_log_test.py $<TARGET_FILE:boogie>)
set_tests_properties(CandumpLog.PythonCanReadsWhatTheSummaryCounts PROPERTIES TIMEOUT 120)

# Training across processes: `mpirun -np 3 boogie train` in a private network namespace, label mpi.
# In the release build only, like the HIL test: its five training runs take 50 s there, three ranks
# oversubscribing two cores, and minutes under the sanitizers.
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  add_executable(train_mpi_test train_mpi_test.cpp)
  target_link_libraries(train_mpi_test PRIVATE boogie_test_support boogie_train boogie_warnings)
  target_compile_definitions(train_mpi_test PRIVATE BOOGIE_EXE="$<TARGET_FILE:boogie>")
  add_dependencies(train_mpi_test boogie)
  gtest_discover_tests(train_mpi_test PROPERTIES TIMEOUT 300 LABELS mpi COST 500)
endif()
