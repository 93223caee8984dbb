# ripsnav::mission: the planner-free part of coordination (environment, certificate, mission
# runner and session, run I/O, heuristic, placement, the plan's types, message and transport
# types). The DDS world process links only this: no Planner, no Agent (checked at configure time
# in cli/CMakeLists.txt and on the world binary's symbols by tests/cli/dds_run_cli_test).
ripsnav_module(mission)
target_link_libraries(ripsnav_mission PUBLIC ripsnav::topology ripsnav::maps OpenMP::OpenMP_CXX
  PRIVATE nlohmann_json::nlohmann_json)
