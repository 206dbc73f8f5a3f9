# Benchmarks: Google Benchmark for time, callgrind for instruction counts (tools/scripts/bench.sh).
find_package(benchmark REQUIRED)

add_executable(tick_bench tick_bench.cpp)
target_link_libraries(tick_bench PRIVATE boogie_core benchmark::benchmark boogie_warnings)

add_executable(plant_bench plant_bench.cpp)
target_link_libraries(plant_bench PRIVATE boogie_core boogie_plant benchmark::benchmark boogie_warnings)

add_executable(train_bench train_bench.cpp)
target_link_libraries(train_bench PRIVATE boogie_env boogie_train benchmark::benchmark boogie_warnings)

add_executable(bus_bench bus_bench.cpp)
target_link_libraries(bus_bench PRIVATE boogie_walk benchmark::benchmark boogie_warnings)

# Runs a fixed number of ticks and nothing else, for `valgrind --tool=callgrind` to count.
add_executable(tick_count tick_count.cpp)
target_link_libraries(tick_count PRIVATE boogie_core boogie_warnings)

# Smoke runs so the benchmarks cannot rot; they assert that they run, not how fast.
add_test(NAME bench.tick_smoke COMMAND tick_bench --benchmark_min_time=0.01)
add_test(NAME bench.tick_count_smoke COMMAND tick_count fixed 100)
add_test(NAME bench.plant_smoke COMMAND plant_bench --benchmark_min_time=0.01)
add_test(NAME bench.bus_smoke COMMAND bus_bench)
add_test(NAME bench.train_smoke COMMAND train_bench --benchmark_min_time=0.01)

# The documented command that regenerates docs/BENCHMARKS.md, as a smoke run into a temporary file
# (release build only: the script runs build/release's benchmarks, the mcu tests' QEMU runs and
# training under mpirun; 2.5 min on 2 cores). The table has 28 rows.
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  add_test(NAME Benchmarks.QuickRunWritesEveryRow COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks_smoke.sh ${PROJECT_SOURCE_DIR} 28)
  set_tests_properties(Benchmarks.QuickRunWritesEveryRow PROPERTIES TIMEOUT 900 COST 400)
endif()
