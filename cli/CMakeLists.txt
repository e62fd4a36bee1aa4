# The `throwmap` command-line tool. One file per subcommand group (cmd_*.cpp).
file(GLOB THROWMAP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(throwmap ${THROWMAP_CLI_SOURCES})
target_link_libraries(throwmap PRIVATE throwmap::core CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(throwmap PRIVATE THROWMAP_VERSION="${PROJECT_VERSION}")
throwmap_warnings(throwmap)
