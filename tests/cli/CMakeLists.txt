# CLI tests: the real `throwmap` binary run as a child process (exit codes, outputs, bad
# input, atomic output files).
include(GoogleTest)
add_executable(throwmap_cli_tests test_cli.cpp test_cli_sweep.cpp)
target_link_libraries(throwmap_cli_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(throwmap_cli_tests PRIVATE THROWMAP_CLI_BINARY="$<TARGET_FILE:throwmap>"
                                                   THROWMAP_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data")
add_dependencies(throwmap_cli_tests throwmap)
throwmap_warnings(throwmap_cli_tests)
gtest_discover_tests(throwmap_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
