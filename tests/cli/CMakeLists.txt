# The `boogie` executable, run as a user would: exit codes, messages, files on disk.
add_executable(cli_test cpg_cli_test.cpp walk_cli_test.cpp busload_cli_test.cpp atomic_file_test.cpp)
target_link_libraries(cli_test PRIVATE boogie_test_support boogie_io boogie_warnings)
target_compile_definitions(cli_test PRIVATE BOOGIE_EXE="$<TARGET_FILE:boogie>")
add_dependencies(cli_test boogie)
gtest_discover_tests(cli_test PROPERTIES TIMEOUT 120)
