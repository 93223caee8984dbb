file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ripsnav ${srcs})
target_compile_definitions(ripsnav PRIVATE RIPSNAV_VERSION="${RIPSNAV_GIT_DESCRIBE}"
  RIPSNAV_SCRIPTS_DIR="${CMAKE_SOURCE_DIR}/scripts")  # bench runs scripts/fig6_2.py
target_link_libraries(ripsnav PRIVATE ripsnav::topology ripsnav::maps CLI11::CLI11 nlohmann_json::nlohmann_json)
foreach(m coordination render)
  if(TARGET ripsnav_${m})
    target_link_libraries(ripsnav PRIVATE ripsnav::${m})
  endif()
endforeach()
# The DDS mode (run --mode dds, agent): only with Cyclone DDS; without it both say so.
if(TARGET ripsnav_dds_world)
  target_link_libraries(ripsnav PRIVATE ripsnav::dds_world ripsnav::dds_agent)
  target_compile_definitions(ripsnav PRIVATE RIPSNAV_HAS_DDS=1)
endif()
