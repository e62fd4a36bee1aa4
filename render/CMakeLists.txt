# throwmap_render: offscreen rendering of scene descriptions through EGL (Mesa's
# surfaceless platform on CPU machines, the EGL device platform on GPUs), PNG encoding,
# the scene builder from core objects, and the paper's figures. core never links it.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(PNG REQUIRED)

file(GLOB THROWMAP_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(throwmap_render STATIC ${THROWMAP_RENDER_SOURCES})
add_library(throwmap::render ALIAS throwmap_render)
target_include_directories(throwmap_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(throwmap_render PUBLIC throwmap::core Threads::Threads
                                      PRIVATE OpenGL::OpenGL OpenGL::EGL PNG::PNG nlohmann_json::nlohmann_json)
# Core-profile entry points straight from libOpenGL (glvnd): no loader needed.
target_compile_definitions(throwmap_render PRIVATE GL_GLEXT_PROTOTYPES EGL_EGLEXT_PROTOTYPES)
throwmap_warnings(throwmap_render)
