ripsnav_module(render)
pkg_check_modules(OSMesa REQUIRED IMPORTED_TARGET osmesa)
find_package(Freetype REQUIRED)
# No libGL: OSMesa (llvmpipe) exports the GL entry points used here (GL 3.3-level calls in a
# 4.5 core context; the 4.5-only DSA calls are not exported and are not used).
target_link_libraries(ripsnav_render PUBLIC ripsnav::topology ripsnav::maps
  PRIVATE PkgConfig::OSMesa PNG::PNG Freetype::Freetype OpenMP::OpenMP_CXX
  nlohmann_json::nlohmann_json)
target_compile_definitions(ripsnav_render PRIVATE GL_GLEXT_PROTOTYPES=1)
