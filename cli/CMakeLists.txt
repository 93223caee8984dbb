# ripsnav-world (the DDS mode's world process) is built from these alone: no planner, no agent.
set(world_srcs world_main.cpp cli_main.cpp run_core.cpp run_support.cpp dds_children.cpp)
list(TRANSFORM world_srcs PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)

# The version is taken at build time (scripts/write_version.cmake), not at configure time.
set(version_cpp ${CMAKE_BINARY_DIR}/generated/version.cpp)
add_custom_target(ripsnav_version_file
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${version_cpp}
          -P ${CMAKE_SOURCE_DIR}/scripts/write_version.cmake
  BYPRODUCTS ${version_cpp} VERBATIM)
add_library(ripsnav_version STATIC ${version_cpp})
add_dependencies(ripsnav_version ripsnav_version_file)
target_include_directories(ripsnav_version PRIVATE ${CMAKE_SOURCE_DIR})

file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM srcs ${CMAKE_CURRENT_SOURCE_DIR}/world_main.cpp)
add_executable(ripsnav ${srcs})
target_compile_definitions(ripsnav PRIVATE
  RIPSNAV_SCRIPTS_DIR="${CMAKE_SOURCE_DIR}/scripts")  # bench runs scripts/fig6_2.py
target_link_libraries(ripsnav PRIVATE ripsnav_version)
target_link_libraries(ripsnav PRIVATE ripsnav::topology ripsnav::maps CLI11::CLI11 nlohmann_json::nlohmann_json)
foreach(m modes planner decentralized render)
  if(TARGET ripsnav_${m})
    target_link_libraries(ripsnav PRIVATE ripsnav::${m})
  endif()
endforeach()
# The DDS mode (run --mode dds, agent): only with Cyclone DDS; without it both say so.
if(TARGET ripsnav_dds_world)
  target_link_libraries(ripsnav PRIVATE ripsnav::dds_agent)
  target_compile_definitions(ripsnav PRIVATE RIPSNAV_HAS_DDS=1)
  # The world owns the physics and links only the planner-free libraries (checked: the link
  # libraries below, and the test DdsRunCli.WorldBinaryHasNoPlannerOrAgent on its symbols).
  add_executable(ripsnav-world ${world_srcs})
  target_compile_definitions(ripsnav-world PRIVATE RIPSNAV_HAS_DDS=1)
  target_link_libraries(ripsnav-world PRIVATE ripsnav_version)
  target_link_libraries(ripsnav-world PRIVATE ripsnav::dds_world ripsnav::mission CLI11::CLI11)
  add_dependencies(ripsnav ripsnav-world)  # run --mode dds starts it
  # Configure-time check of the declared dependencies (the symbol test checks the result).
  foreach(lib ripsnav_dds_world ripsnav_dds ripsnav_mission)
    get_target_property(deps ${lib} LINK_LIBRARIES)
    foreach(bad ripsnav::planner ripsnav_planner ripsnav::decentralized ripsnav_decentralized
                ripsnav::dds_agent ripsnav_dds_agent)
      if(bad IN_LIST deps)
        message(FATAL_ERROR "${lib} links ${bad}: the DDS world must not link the planner or the agents")
      endif()
    endforeach()
  endforeach()
endif()
