cmake_minimum_required(VERSION 3.22)
project(throwmap VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(THROWMAP_WERROR "Treat warnings in throwmap's own targets as errors" OFF)
option(THROWMAP_BUILD_TESTS "Build the test suite" ON)
option(THROWMAP_BUILD_BENCH "Build the Google Benchmark binaries" ON)

include(cmake/Warnings.cmake)
include(cmake/Dependencies.cmake)

# Where the shipped robot lives; baked into binaries so `throwmap` works from any directory.
set(THROWMAP_ASSETS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/assets" CACHE PATH "Directory holding the robot assets")

add_subdirectory(core)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
  add_subdirectory(tools)
endif()
# render/ (EGL offscreen figures) depends on core only; server and cli link it.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
add_subdirectory(server)
add_subdirectory(cli)

if(THROWMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(THROWMAP_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(GNUInstallDirs)
install(TARGETS throwmap RUNTIME DESTINATION bin)
install(DIRECTORY assets/ DESTINATION assets)
# The built front end (scripts/build-web.sh writes web/dist before the install step).
install(DIRECTORY web/dist/ DESTINATION share/throwmap/web OPTIONAL)
if(TARGET throwmap-server)
  install(TARGETS throwmap-server RUNTIME DESTINATION bin)
endif()
