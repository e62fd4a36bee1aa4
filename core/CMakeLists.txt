# throwmap_core: model, kinematics, collision, SRM, planning, simulation. No network, no GL.
file(GLOB_RECURSE THROWMAP_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(throwmap_core STATIC ${THROWMAP_CORE_SOURCES})
add_library(throwmap::core ALIAS throwmap_core)
target_include_directories(throwmap_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# GLPK (Debian libglpk-dev) solves the per-sample velocity-capability LP; it ships no
# CMake or pkg-config file.
find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED)
find_library(GLPK_LIBRARY glpk REQUIRED)
# libccd (Debian libccd-dev, FCL's GJK/MPR library): boolean GJK in the collision narrow phase.
find_path(CCD_INCLUDE_DIR ccd/ccd.h REQUIRED)
find_library(CCD_LIBRARY ccd REQUIRED)
target_include_directories(throwmap_core SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS} ${NANOFLANN_INCLUDE_DIR} ${GLPK_INCLUDE_DIR} ${CCD_INCLUDE_DIR})
target_link_libraries(throwmap_core
  PUBLIC Eigen3::Eigen Threads::Threads
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE throwmap_bullet assimp::assimp ${urdfdom_LIBRARIES} throwmap_tinyxml ${GLPK_LIBRARY} ${CCD_LIBRARY}
          ${HACD_LIBRARY} meshoptimizer::meshoptimizer)
target_compile_definitions(throwmap_core PRIVATE
  THROWMAP_ASSETS_DIR="${THROWMAP_ASSETS_DIR}"
  THROWMAP_VERSION="${PROJECT_VERSION}")
throwmap_warnings(throwmap_core)
