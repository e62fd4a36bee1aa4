# Tests of the offline tools (tools/): throwmap-genmodel reproduces the committed assets.
include(GoogleTest)

get_filename_component(THROWMAP_TOOLS_TEST_ASSETS "${CMAKE_CURRENT_SOURCE_DIR}/../../assets" ABSOLUTE)
get_filename_component(THROWMAP_TOOLS_TEST_DATA "${CMAKE_CURRENT_SOURCE_DIR}/../data" ABSOLUTE)

add_executable(test_hubo_model_gen test_hubo_model_gen.cpp)
target_link_libraries(test_hubo_model_gen PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json urdfdom::urdfdom_model)
throwmap_warnings(test_hubo_model_gen)
target_compile_definitions(test_hubo_model_gen PRIVATE
  GENMODEL_EXE="$<TARGET_FILE:throwmap-genmodel>"
  ASSETS_DIR="${THROWMAP_TOOLS_TEST_ASSETS}"
  TEST_DATA_DIR="${THROWMAP_TOOLS_TEST_DATA}")
# The test runs the generator, so it must be built first.
add_dependencies(test_hubo_model_gen throwmap-genmodel)
gtest_discover_tests(test_hubo_model_gen DISCOVERY_TIMEOUT 60)
