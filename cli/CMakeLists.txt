# The `throwmap` command-line tool. One file per subcommand group (cmd_*.cpp).
file(GLOB THROWMAP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(throwmap ${THROWMAP_CLI_SOURCES})
# throwmap::server for `throwmap serve` (the same entry point as throwmap-server).
target_link_libraries(throwmap PRIVATE throwmap::core throwmap::server CLI11::CLI11 nlohmann_json::nlohmann_json)
# throwmap::render for `throwmap render` (EGL offscreen images and figures).
target_link_libraries(throwmap PRIVATE throwmap::render)
target_compile_definitions(throwmap PRIVATE THROWMAP_VERSION="${PROJECT_VERSION}")
throwmap_warnings(throwmap)
