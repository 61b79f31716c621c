# renderer/: OpenGL through glad 2 (generated at build time from the spec
# python3-glad ships), on a GLFW window or an OSMesa offscreen context.
find_package(glfw3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
# Debian's libstb is compiled: link it, never define STB_*_IMPLEMENTATION.
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

set(GLAD_DIR ${PROJECT_BINARY_DIR}/glad)
add_custom_command(
  OUTPUT ${GLAD_DIR}/src/gl.c ${GLAD_DIR}/include/glad/gl.h
  COMMAND glad --api gl:core=3.3 --out-path ${GLAD_DIR} --reproducible --quiet c
  COMMENT "Generating the glad 2 OpenGL 3.3 core loader")
add_library(ainb_glad STATIC ${GLAD_DIR}/src/gl.c)
target_include_directories(ainb_glad SYSTEM PUBLIC ${GLAD_DIR}/include)
set_target_properties(ainb_glad PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Dear ImGui: the package's library plus its OpenGL3 backend compiled here
# with glad as the loader (the prebuilt backend cannot load GL under OSMesa).
# The library and its include folder come from pkg-config (imgui.pc); the
# backend source from the package's examples, or -DIMGUI_OPENGL3_BACKEND=FILE.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
pkg_get_variable(IMGUI_PREFIX imgui prefix)
find_file(IMGUI_OPENGL3_BACKEND imgui_impl_opengl3.cpp
  PATHS ${IMGUI_PREFIX}/share/doc/libimgui-dev/examples/backends ${IMGUI_PREFIX}/share/imgui/backends
  NO_DEFAULT_PATH DOC "Dear ImGui's OpenGL3 backend source (compiled here with glad)")
if(NOT IMGUI_OPENGL3_BACKEND)
  message(FATAL_ERROR "imgui_impl_opengl3.cpp not found (Debian: libimgui-dev ships it); pass -DIMGUI_OPENGL3_BACKEND=FILE")
endif()
add_library(ainb_imgui STATIC ${IMGUI_OPENGL3_BACKEND})
target_include_directories(ainb_imgui SYSTEM PUBLIC ${IMGUI_INCLUDE_DIRS} ${IMGUI_INCLUDEDIR}/backends)
target_compile_definitions(ainb_imgui PUBLIC IMGUI_IMPL_OPENGL_LOADER_CUSTOM)
target_compile_options(ainb_imgui PRIVATE -include ${GLAD_DIR}/include/glad/gl.h)
target_link_libraries(ainb_imgui PUBLIC ainb_glad PkgConfig::IMGUI glfw PkgConfig::STB)

# Shaders from shaders/ embedded as strings (one source for both surfaces).
file(GLOB AINB_SHADER_FILES ${PROJECT_SOURCE_DIR}/shaders/*.vert ${PROJECT_SOURCE_DIR}/shaders/*.frag)
set(AINB_EMBEDDED_SHADERS ${PROJECT_BINARY_DIR}/generated/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${AINB_EMBEDDED_SHADERS}
  COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${PROJECT_SOURCE_DIR}/shaders -DOUT=${AINB_EMBEDDED_SHADERS}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${AINB_SHADER_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding shaders")

add_library(ainb_renderer STATIC surface.cpp surface_osmesa.cpp surface_glfw.cpp body.cpp camera.cpp
  clip_view.cpp gl_renderer.cpp render_job.cpp ${AINB_EMBEDDED_SHADERS})
target_include_directories(ainb_renderer PUBLIC ${PROJECT_SOURCE_DIR})
# OSMesa first: it must win over any libGL for the offscreen context.
target_link_libraries(ainb_renderer PUBLIC PkgConfig::OSMESA ainb_glad ainb_imgui glfw ainb_motion)
target_compile_options(ainb_renderer PRIVATE ${AINB_WARNINGS})
