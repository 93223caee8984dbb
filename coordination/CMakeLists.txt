# ripsnav::mission: the planner-free part of coordination (world environment, certificate, mission
# runner, run I/O, heuristic, placement, message types). The DDS world process links only this:
# no Planner, no Agent (tests/cli/dds_world_link_test checks the world binary's symbols).
set(mission_srcs certificate.cpp heuristic.cpp mission.cpp placement.cpp plan_names.cpp
    point_grid.cpp run_folder.cpp run_io.cpp transport.cpp world_env.cpp)
list(TRANSFORM mission_srcs PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
add_library(ripsnav_mission STATIC ${mission_srcs})
add_library(ripsnav::mission ALIAS ripsnav_mission)
target_include_directories(ripsnav_mission PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ripsnav_mission PUBLIC ripsnav::topology ripsnav::maps OpenMP::OpenMP_CXX)

# ripsnav::coordination: the planners and the agents (every other source here).
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM srcs ${mission_srcs})
add_library(ripsnav_coordination STATIC ${srcs})
add_library(ripsnav::coordination ALIAS ripsnav_coordination)
target_include_directories(ripsnav_coordination PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ripsnav_coordination PUBLIC ripsnav::mission)
if(RIPSNAV_WITH_DDS)
  add_subdirectory(dds)
endif()
