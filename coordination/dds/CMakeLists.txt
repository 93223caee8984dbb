# ripsnav::dds: the Cyclone DDS transport. The only target that includes or links Cyclone.
idlc_generate(TARGET ripsnav_dds_msgs FILES ${CMAKE_CURRENT_SOURCE_DIR}/ripsnav_msgs.idl)
add_library(ripsnav_dds STATIC dds_transport.cpp dds_transport_domain.cpp
  dds_transport_participant.cpp dds_transport_samples.cpp dds_transport_discovery.cpp)
add_library(ripsnav::dds ALIAS ripsnav_dds)
target_include_directories(ripsnav_dds PUBLIC ${CMAKE_SOURCE_DIR})
# The generated C sources and headers stay private (as does dds_transport_impl.hpp): users see
# dds_transport.hpp only.
# Message and Transport (mission/transport.hpp) are planner-free: ripsnav::mission.
target_link_libraries(ripsnav_dds PUBLIC ripsnav::mission PRIVATE ripsnav_dds_msgs CycloneDDS::ddsc)

# The DDS mode's two sides (dds_world_protocol.hpp). The world side owns the physics and answers
# sensing; it links no Agent and no Planner (ripsnav::mission only: the StepPlanner interface is a
# header). The agent side runs Agents. Both reach Cyclone only through ripsnav::dds.
add_library(ripsnav_dds_world STATIC dds_planner.cpp)
add_library(ripsnav::dds_world ALIAS ripsnav_dds_world)
target_link_libraries(ripsnav_dds_world PUBLIC ripsnav::dds ripsnav::mission)
add_library(ripsnav_dds_agent STATIC dds_agent_host.cpp dds_scenario_agents.cpp)
add_library(ripsnav::dds_agent ALIAS ripsnav_dds_agent)
target_link_libraries(ripsnav_dds_agent PUBLIC ripsnav::dds ripsnav::decentralized)
