# coordination/*: one library per folder. The arrows point down only:
#   modes -> planner, decentralized -> mission -> topology, maps -> geometry;
#   dds -> decentralized, mission.
# ripsnav::mission is planner-free: the DDS world process links only it (and ripsnav::dds_world).
add_subdirectory(mission)
add_subdirectory(planner)
add_subdirectory(decentralized)
add_subdirectory(modes)
if(RIPSNAV_WITH_DDS)
  add_subdirectory(dds)
endif()
