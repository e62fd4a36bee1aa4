# Server tests: router in-process (no sockets), integration against the real listener on
# an ephemeral port (Beast client, curl, and the throwmap-server binary), OpenAPI vs routes.
include(GoogleTest)
file(GLOB THROWMAP_SERVER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*.cpp)
add_executable(throwmap_server_tests ${THROWMAP_SERVER_TESTS})
target_link_libraries(throwmap_server_tests PRIVATE throwmap::server GTest::gtest_main)
target_compile_definitions(throwmap_server_tests PRIVATE
  THROWMAP_SERVER_TEST_DATA="${CMAKE_CURRENT_LIST_DIR}/data"
  THROWMAP_SERVER_OPENAPI="${CMAKE_SOURCE_DIR}/server/openapi.json"
  THROWMAP_SERVER_BINARY="$<TARGET_FILE:throwmap-server>"
  BOOST_ASIO_NO_DEPRECATED)
add_dependencies(throwmap_server_tests throwmap-server)
throwmap_warnings(throwmap_server_tests)
gtest_discover_tests(throwmap_server_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
