# throwmap-genmodel: the reproducible generator of assets/hubo_khr4 (and the test robots' meshes).
add_executable(throwmap-genmodel main.cpp)
target_link_libraries(throwmap-genmodel PRIVATE nlohmann_json::nlohmann_json)
target_compile_features(throwmap-genmodel PRIVATE cxx_std_20)
throwmap_warnings(throwmap-genmodel)
# Bit-for-bit output: never fuse a*b+c into an FMA (results would depend on -march).
target_compile_options(throwmap-genmodel PRIVATE -ffp-contract=off)
# build/tools/throwmap-genmodel, the path the asset README documents.
set_target_properties(throwmap-genmodel PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tools")
