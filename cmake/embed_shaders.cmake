# Writes OUT (a .cpp) holding every shaders/*.{vert,frag} as a string, so the
# binaries need no shader files at run time. Both surfaces use these.
file(GLOB files ${SHADER_DIR}/*.vert ${SHADER_DIR}/*.frag)
list(SORT files)
set(body "// Generated from shaders/ by cmake/embed_shaders.cmake. Do not edit.\n#include <map>\n#include <string>\nnamespace ainb::renderer {\nconst std::map<std::string, std::string>& EmbeddedShaders() {\n  static const std::map<std::string, std::string> shaders = {\n")
foreach(f ${files})
  get_filename_component(name ${f} NAME)
  file(READ ${f} text)
  string(APPEND body "    {\"${name}\", R\"ainbglsl(${text})ainbglsl\"},\n")
endforeach()
string(APPEND body "  };\n  return shaders;\n}\n}  // namespace ainb::renderer\n")
file(WRITE ${OUT}.new "${body}")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUT}.new ${OUT})
