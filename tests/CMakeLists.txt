find_package(GTest REQUIRED)
include(GoogleTest)
# One test executable per module: tests/<module>/*_test.cpp -> <module>_tests.
function(ripsnav_module_tests module)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(${module}_tests ${srcs})
  target_link_libraries(${module}_tests PRIVATE ${ARGN} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${module}_tests PRIVATE
    RIPSNAV_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    RIPSNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    RIPSNAV_BINARY="${CMAKE_BINARY_DIR}/bin/ripsnav")
  gtest_discover_tests(${module}_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

ripsnav_module_tests(geometry ripsnav::geometry CGAL::CGAL)
ripsnav_module_tests(topology ripsnav::topology)
# The OctoMap tests write their own trees with OctoMap.
ripsnav_module_tests(maps ripsnav::maps octomap)
if(TARGET ripsnav_coordination)
  ripsnav_module_tests(coordination ripsnav::coordination)
endif()
if(TARGET ripsnav_render)
  ripsnav_module_tests(render ripsnav::render)
endif()
# CLI tests run the built executable; they are not part of the sanitizer pass.
if(TARGET ripsnav)
  ripsnav_module_tests(cli nlohmann_json::nlohmann_json)
  if(TARGET cli_tests)
    add_dependencies(cli_tests ripsnav)
  endif()
endif()
