# throwmap_server: router + handlers (pure Request -> Response), the job system and the
# Beast listener; throwmap-server: the binary. No kinematics or collision logic here.
find_package(Boost 1.81 REQUIRED)
# zlib: gzip Content-Encoding of the mesh and point buffers (src/compress.cpp).
find_package(ZLIB REQUIRED)

# The OpenAPI document is embedded so the binary serves it from any directory.
set(THROWMAP_OPENAPI_JSON ${CMAKE_CURRENT_SOURCE_DIR}/openapi.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${THROWMAP_OPENAPI_JSON})
file(READ ${THROWMAP_OPENAPI_JSON} THROWMAP_OPENAPI_TEXT)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/openapi_embed.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/openapi_embed.cpp @ONLY)
# The document is one raw string literal of about 70 kB: past the 65,536 characters the
# standard asks compilers to accept (GCC and Clang both take it; Clang warns).
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/openapi_embed.cpp PROPERTIES COMPILE_OPTIONS -Wno-overlength-strings)

file(GLOB THROWMAP_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(throwmap_server STATIC ${THROWMAP_SERVER_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/openapi_embed.cpp)
add_library(throwmap::server ALIAS throwmap_server)
target_include_directories(throwmap_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(throwmap_server PUBLIC throwmap::core nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads
                                      Boost::headers ZLIB::ZLIB)
target_compile_definitions(throwmap_server PRIVATE
  THROWMAP_VERSION="${PROJECT_VERSION}"
  THROWMAP_WEB_DIR="${CMAKE_SOURCE_DIR}/web"
  BOOST_ASIO_NO_DEPRECATED)
# throwmap::render for /api/render.png (EGL offscreen images).
target_link_libraries(throwmap_server PRIVATE throwmap::render)
throwmap_warnings(throwmap_server)

add_executable(throwmap-server ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(throwmap-server PRIVATE throwmap::server)
target_compile_definitions(throwmap-server PRIVATE THROWMAP_VERSION="${PROJECT_VERSION}")
throwmap_warnings(throwmap-server)

# libFuzzer target for the request decoders: clang only (scripts/fuzz.sh builds and runs it).
option(THROWMAP_FUZZ "Build the libFuzzer request-decoder target (needs clang)" OFF)
if(THROWMAP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "THROWMAP_FUZZ needs clang++ (CMAKE_CXX_COMPILER=clang++)")
  endif()
  add_executable(fuzz_request ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_request.cpp)
  target_link_libraries(fuzz_request PRIVATE throwmap::server)
  target_compile_definitions(fuzz_request PRIVATE
    THROWMAP_FUZZ_URDF="${CMAKE_SOURCE_DIR}/tests/server/data/arm/arm.urdf")
  target_compile_options(fuzz_request PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_request PRIVATE -fsanitize=fuzzer)
  throwmap_warnings(fuzz_request)
endif()
