# Render tests: pixels of known scenes (llvmpipe here, any EGL elsewhere), PNG coding,
# size limits, the unavailable path (THROWMAP_RENDER=off), the figures, and the
# /api/render.png route in-process. THROWMAP_RENDER=off in the environment skips the
# tests that need a GL context, with that reason; without it a missing EGL fails them.
include(GoogleTest)
file(GLOB THROWMAP_RENDER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*.cpp)
add_executable(throwmap_render_tests ${THROWMAP_RENDER_TESTS})
target_link_libraries(throwmap_render_tests PRIVATE throwmap::render throwmap::server GTest::gtest_main
                                            nlohmann_json::nlohmann_json)
target_include_directories(throwmap_render_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(throwmap_render_tests PRIVATE
  THROWMAP_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data"
  THROWMAP_ASSETS_DIR="${THROWMAP_ASSETS_DIR}"
  THROWMAP_SERVER_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/server/data")
throwmap_warnings(throwmap_render_tests)
gtest_discover_tests(throwmap_render_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
