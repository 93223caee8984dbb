# The Python package `ripsnav`: the compiled extension ripsnav._ripsnav (pybind11) over the
# library's mission API, plus the thin pure-Python layer in ripsnav/. Both land in
# <build>/python/ripsnav/, so PYTHONPATH=<build>/python imports the package straight from the build.
file(GLOB bind_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(ripsnav_python MODULE ${bind_srcs})
set_target_properties(ripsnav_python PROPERTIES
  OUTPUT_NAME _ripsnav
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/ripsnav)
target_include_directories(ripsnav_python PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(ripsnav_python PRIVATE ripsnav::modes ripsnav::mission ripsnav::maps
  ripsnav::topology ripsnav_version yaml-cpp)
# render() and mode dds spawn the executable next to the build's (not linked in).
target_compile_definitions(ripsnav_python PRIVATE
  RIPSNAV_BINARY_DIR="${CMAKE_BINARY_DIR}/bin")

# The pure-Python layer, copied on every build (only when changed).
file(GLOB py_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ripsnav/*.py)
set(py_out "")
foreach(f ${py_srcs})
  get_filename_component(n ${f} NAME)
  set(o ${CMAKE_BINARY_DIR}/python/ripsnav/${n})
  add_custom_command(OUTPUT ${o} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${o}
                     DEPENDS ${f} VERBATIM)
  list(APPEND py_out ${o})
endforeach()
add_custom_target(ripsnav_python_files ALL DEPENDS ${py_out})
add_dependencies(ripsnav_python ripsnav_python_files)

# cmake --install <build> --component python: into the dist-packages folder of /usr/local that
# Debian's /usr/bin/python3 searches (/usr/local/lib/python3.X/dist-packages).
set(RIPSNAV_PYTHON_INSTALL_DIR
  "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
  CACHE STRING "Python package folder, relative to CMAKE_INSTALL_PREFIX")
install(TARGETS ripsnav_python LIBRARY DESTINATION ${RIPSNAV_PYTHON_INSTALL_DIR}/ripsnav
        COMPONENT python EXCLUDE_FROM_ALL)
install(FILES ${py_srcs} DESTINATION ${RIPSNAV_PYTHON_INSTALL_DIR}/ripsnav
        COMPONENT python EXCLUDE_FROM_ALL)
