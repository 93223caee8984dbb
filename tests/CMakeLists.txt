find_package(GTest REQUIRED)
include(GoogleTest)
# One test executable per module: tests/<module>/*_test.cpp -> <name>_tests, where name is the
# module's last folder (coordination/planner -> planner_tests).
function(ripsnav_module_tests module)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  get_filename_component(name ${module} NAME)
  # DDS tests are their own executable (below), built only with RIPSNAV_WITH_DDS.
  list(FILTER srcs EXCLUDE REGEX "/dds_[^/]*_test\\.cpp$")
  if(NOT srcs)
    return()
  endif()
  add_executable(${name}_tests ${srcs})
  target_link_libraries(${name}_tests PRIVATE ${ARGN} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name}_tests PRIVATE
    RIPSNAV_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    RIPSNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    RIPSNAV_BINARY="${CMAKE_BINARY_DIR}/bin/ripsnav")
  gtest_discover_tests(${name}_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

ripsnav_module_tests(geometry ripsnav::geometry CGAL::CGAL)
ripsnav_module_tests(topology ripsnav::topology)
# The OctoMap tests write their own trees with OctoMap.
ripsnav_module_tests(maps ripsnav::maps octomap)
ripsnav_module_tests(coordination/mission ripsnav::mission ripsnav::planner)
ripsnav_module_tests(coordination/planner ripsnav::planner)
ripsnav_module_tests(coordination/decentralized ripsnav::decentralized ripsnav::planner)
# The mission API against `ripsnav run` (the binary must be built).
ripsnav_module_tests(coordination/modes ripsnav::modes)
if(TARGET ripsnav AND TARGET modes_tests)
  add_dependencies(modes_tests ripsnav)
  target_compile_definitions(modes_tests PRIVATE RIPSNAV_HAVE_BINARY=1)
endif()
# Cyclone DDS transport: tests plus the peer process they spawn. Every test has its own DDS
# domain and a TIMEOUT, so a missing peer fails the test instead of hanging ctest.
if(TARGET ripsnav_dds)
  add_executable(dds_transport_peer coordination/dds/dds_transport_peer.cpp)
  target_link_libraries(dds_transport_peer PRIVATE ripsnav::dds)
  add_executable(dds_transport_tests coordination/dds/dds_transport_test.cpp)
  target_link_libraries(dds_transport_tests PRIVATE ripsnav::dds GTest::gtest_main)
  target_compile_definitions(dds_transport_tests PRIVATE
    RIPSNAV_DDS_PEER="$<TARGET_FILE:dds_transport_peer>")
  add_dependencies(dds_transport_tests dds_transport_peer)
  gtest_discover_tests(dds_transport_tests DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS unit TIMEOUT 30)
endif()
# The agent side's memory of its own sensing (header-only, no DDS traffic).
if(TARGET ripsnav_dds_agent)
  add_executable(dds_agent_tests coordination/dds/sense_memory_test.cpp)
  target_link_libraries(dds_agent_tests PRIVATE ripsnav::dds_agent GTest::gtest_main)
  gtest_discover_tests(dds_agent_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 30)
endif()
# The DDS mode's world side (DdsPlanner) against a scripted agent in the same process.
if(TARGET ripsnav_dds_world)
  add_executable(dds_planner_tests coordination/dds/dds_planner_test.cpp)
  target_link_libraries(dds_planner_tests PRIVATE ripsnav::dds_world GTest::gtest_main)
  gtest_discover_tests(dds_planner_tests DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS unit TIMEOUT 60)
endif()
if(TARGET ripsnav_render)
  ripsnav_module_tests(render ripsnav::render)
endif()
# CLI tests run the built executable; they are not part of the sanitizer pass.
if(TARGET ripsnav)
  ripsnav_module_tests(cli nlohmann_json::nlohmann_json)
  if(TARGET cli_tests)
    add_dependencies(cli_tests ripsnav)
    if(NOT TARGET ripsnav_dds_world)
      target_compile_definitions(cli_tests PRIVATE RIPSNAV_TEST_WITHOUT_DDS=1)
    endif()
  endif()
  # run --mode dds end to end (agent processes over Cyclone DDS); its own DDS domain per test.
  if(TARGET ripsnav_dds_world)
    add_executable(dds_run_cli_tests cli/dds_run_cli_test.cpp)
    target_link_libraries(dds_run_cli_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
    target_compile_definitions(dds_run_cli_tests PRIVATE
      RIPSNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}" RIPSNAV_BINARY="${CMAKE_BINARY_DIR}/bin/ripsnav"
      RIPSNAV_WORLD_BINARY="$<TARGET_FILE:ripsnav-world>")
    add_dependencies(dds_run_cli_tests ripsnav ripsnav-world)
    gtest_discover_tests(dds_run_cli_tests DISCOVERY_TIMEOUT 60
      PROPERTIES LABELS unit TIMEOUT 120)
  endif()
endif()
# The Python package (python/): pytest over the built package, one ctest entry per file. They
# compare with the built `ripsnav`, so they need it; the install test runs cmake --install.
if(RIPSNAV_WITH_PYTHON AND TARGET ripsnav AND TARGET ripsnav_python)
  file(GLOB py_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(t ${py_tests})
    get_filename_component(n ${t} NAME_WE)
    add_test(NAME python.${n}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python.${n} PROPERTIES LABELS unit TIMEOUT 300 ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;RIPSNAV_BINARY=${CMAKE_BINARY_DIR}/bin/ripsnav;RIPSNAV_BUILD_DIR=${CMAKE_BINARY_DIR};RIPSNAV_CMAKE=${CMAKE_COMMAND};OMP_NUM_THREADS=2")
  endforeach()
endif()
