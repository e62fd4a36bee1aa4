# Third-party dependencies, all from Debian 12 packages (see scripts/install-deps.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Bullet REQUIRED)            # MODULE mode: absolute BULLET_LIBRARIES
find_package(assimp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FCL REQUIRED IMPORTED_TARGET fcl)
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
find_path(TINYXML_INCLUDE_DIR tinyxml.h REQUIRED)
find_library(TINYXML_LIBRARY tinyxml REQUIRED)
# Convex decomposition of concave link meshes: HACD from Bullet's extras
# (libbullet-extras-dev), on meshes first simplified by meshoptimizer (libmeshoptimizer-dev).
find_library(HACD_LIBRARY HACD REQUIRED)
find_package(meshoptimizer REQUIRED CONFIG)

add_library(throwmap_bullet INTERFACE)
target_include_directories(throwmap_bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIRS})
target_link_libraries(throwmap_bullet INTERFACE ${BULLET_LIBRARIES})

add_library(throwmap_tinyxml INTERFACE)
target_include_directories(throwmap_tinyxml SYSTEM INTERFACE ${TINYXML_INCLUDE_DIR})
target_link_libraries(throwmap_tinyxml INTERFACE ${TINYXML_LIBRARY})
target_compile_definitions(throwmap_tinyxml INTERFACE TIXML_USE_STL)

if(THROWMAP_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(THROWMAP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
